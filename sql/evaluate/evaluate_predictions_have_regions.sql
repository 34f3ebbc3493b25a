-- grain: whether the predictions view carries regions (runs from before them have none). params: none
-- materialized: query
select count(*) as n
from duckdb_columns()
where table_name = 'stg_predictions' and column_name = 'r90'
