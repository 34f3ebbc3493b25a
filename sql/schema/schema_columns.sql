-- grain: The columns one table of the warehouse's main schema has now. params: $table_name
-- materialized: query
select column_name
from duckdb_columns()
where table_name = $table_name
    and database_name = current_database()
    and schema_name = current_schema()
