-- table: runs
-- The seeds a seed ensemble averages (null: not an ensemble).
alter table runs add column if not exists seeds integer[]
