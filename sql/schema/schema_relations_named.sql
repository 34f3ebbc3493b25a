-- grain: how many tables and views, in any schema, are called this. params: $name
-- materialized: query
select (select count(*) from duckdb_tables() where table_name = $name)
    + (select count(*) from duckdb_views() where view_name = $name) as n
