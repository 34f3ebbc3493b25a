-- grain: The migrations this warehouse has applied (or was created with), by name. params: none
-- materialized: query
select migration
from schema_migrations
order by migration
