-- table: runs
-- Runs recorded before residual targets predicted absolute positions.
alter table runs add column if not exists target varchar default 'absolute'
