-- grain: one row per result of Case 1 on the test split (models and baselines), lowest ADE
-- first: the headline table of the report and of the Prefect artifacts. params: $rows
-- materialized: query
select kind, architecture, size, target, context, physics_order, horizon, lam, ade_m, fde_m, skill_pct,
    ade_reduction_pct
from fct_results where "case" = 'case1'
order by ade_m, fde_m, kind, architecture, size, target, context, physics_order, horizon, lam
limit $rows
