-- table: runs
-- The horizons a run's loss weighted (null: its own).
alter table runs add column if not exists loss_horizons integer[]
