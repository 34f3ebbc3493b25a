-- grain: every bucket's built trip points, as one cache part. params: $files
-- materialized: query
select *
from read_parquet($files, hive_partitioning = false)
