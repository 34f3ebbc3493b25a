-- grain: whether a table of this name is in the warehouse's main schema (1) or not (0). params: $name
-- materialized: query
select count(*) as n
from duckdb_tables()
where table_name = $name and database_name = current_database() and schema_name = current_schema()
