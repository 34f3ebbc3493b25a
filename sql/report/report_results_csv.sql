-- grain: results.csv: every result row, by case, models first, best first. params: none
-- materialized: query
select *
from fct_results
order by "case", kind desc, ade_m
