-- grain: one row per sliding window × horizon of the current data version: split, segment,
-- first step and Case 2 position. params: $windows_file
-- materialized: table
select * from read_parquet($windows_file)
