-- grain: the staged positions of the months new to a gate (the others passed it before). params: $months
-- materialized: query
select *
from warehouse.main.stg_positions
where month in (select unnest($months::varchar[]))
