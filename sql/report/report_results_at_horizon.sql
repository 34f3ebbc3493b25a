-- grain: Case 1 results at one horizon, models first, by skill. params: $h
-- materialized: query
select *
from fct_results
where "case" = 'case1' and horizon = $h
order by kind desc, skill_pct desc
