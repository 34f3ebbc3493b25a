-- grain: one row per completed run × test window × step: predicted and observed lat/lon, and
-- the prediction region (tasks/regions.py; null in runs from before regions).
-- params: $prediction_files
-- materialized: view
with
files as (select * from read_parquet($prediction_files, filename = true, union_by_name = true)),
labelled as (
    select
        regexp_extract(filename, '([^/]+)/predictions\.parquet$', 1) as run_id,
        * exclude (filename),
    from files
)
select * from labelled
