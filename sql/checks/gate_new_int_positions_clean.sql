-- grain: the clean positions of the months new to a gate (the others passed it before). params: $months
-- materialized: query
select *
from warehouse.main.int_positions_clean
where strftime(ts, '%Y-%m') in (select unnest($months::varchar[]))
