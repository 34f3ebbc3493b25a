-- grain: one row per completed run × test window × step: predicted and observed lat/lon.
-- params: $prediction_files
-- materialized: view
with
files as (select * from read_parquet($prediction_files, filename = true)),
labelled as (
    select
        regexp_extract(filename, '([^/]+)/predictions\.parquet$', 1) as run_id,
        * exclude (filename),
    from files
)
select * from labelled
