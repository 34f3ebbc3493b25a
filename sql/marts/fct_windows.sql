-- grain: one row per sliding window × horizon of the current data version: split, segment,
-- first step and Case 2 position: a view over the version's Parquet file.
-- params: $windows_file (relative to the data dir, as fct_trip_points' file)
-- materialized: view
select * from read_parquet($windows_file)
