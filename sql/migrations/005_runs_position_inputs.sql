-- table: runs
-- Runs recorded before position inputs had none.
alter table runs add column if not exists position_inputs boolean default false
