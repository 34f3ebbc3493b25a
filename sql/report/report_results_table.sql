-- grain: Table 6: every result row in the grid's order. params: none
-- materialized: query
select *
from fct_results
order by kind desc, architecture, size, target, context, horizon, physics_order, "case"
