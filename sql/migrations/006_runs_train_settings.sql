-- table: runs
-- The training settings a run was fitted with (null: not recorded then).
alter table runs add column if not exists train_settings varchar
