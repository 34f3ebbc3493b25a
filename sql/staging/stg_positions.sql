-- grain: one row per archived position report, as ingested. params: $archive_files
-- materialized: view
select * from read_parquet($archive_files, hive_partitioning = true, union_by_name = true)
