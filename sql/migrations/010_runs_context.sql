-- table: runs
-- Runs recorded before the lanes context had none.
alter table runs add column if not exists context varchar default 'none'
