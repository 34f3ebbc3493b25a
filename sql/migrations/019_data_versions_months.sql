-- table: data_versions
-- The months each prepared version's data came from (null: recorded before).
alter table data_versions add column if not exists months json
