-- table: runs
-- A failed run's error.log, relative to the data dir (null: none kept).
alter table runs add column if not exists error_log varchar
