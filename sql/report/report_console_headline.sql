-- grain: one row per result of Case 1 on the test split, rounded for the terminal (what
-- `vessel-pinn run` and `report` print): lowest unrounded ADE first, ties in a fixed order.
-- params: $minutes_per_step (the data version's grid step in minutes: facts.minutes(1, step_s))
-- materialized: query
select kind, architecture as model, case when kind != 'baseline' then size end as size,
    case when kind != 'baseline' then target end as target, context, physics_order as "order",
    horizon * $minutes_per_step as minutes, lam as lambda, round(ade_m) as ade_m, round(fde_m) as fde_m,
    round(skill_pct, 1) as skill_pct, round(ade_reduction_pct, 1) as ade_change_pct
from fct_results where "case" = 'case1'
order by fct_results.ade_m, fct_results.fde_m, kind, architecture, size, target, context, physics_order, lam
