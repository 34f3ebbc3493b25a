-- table: runs
-- Runs recorded before baselines were runs are all models.
alter table runs add column if not exists kind varchar default 'model'
