-- table: runs
-- The code a run was fitted with (null: not recorded then).
alter table runs add column if not exists code_version varchar
