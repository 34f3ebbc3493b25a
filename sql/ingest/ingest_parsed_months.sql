-- grain: one row per month a parsed input file holds. params: $parsed (its Parquet file)
-- materialized: query
select distinct strftime(ts, '%Y-%m') as month
from read_parquet($parsed)
order by month
