-- table: runs
-- Runs recorded before the along-track frame worked in north/east.
alter table runs add column if not exists frame varchar default 'north_east'
