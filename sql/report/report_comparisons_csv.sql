-- grain: comparisons.csv: every paired comparison, in a stable order. params: none
-- materialized: query
select *
from fct_comparisons
order by "case", metric, comparison, architecture, size, target, context, horizon, treatment,
    control
