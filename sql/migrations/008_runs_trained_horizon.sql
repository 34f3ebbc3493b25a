-- table: runs
-- The horizon a derived run's model was trained at (null: trained at its own).
alter table runs add column if not exists trained_horizon integer
