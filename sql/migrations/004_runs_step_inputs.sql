-- table: runs
-- Runs recorded before step inputs had none.
alter table runs add column if not exists step_inputs boolean default false
