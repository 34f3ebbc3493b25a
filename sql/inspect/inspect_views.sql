-- grain: one row per view of the warehouse, by name: what verify binds. params: none
-- materialized: query
select view_name
from duckdb_views()
where not internal
order by view_name
