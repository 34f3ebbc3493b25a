-- grain: one row: of the completed model and seed-ensemble runs of $data_version whose λ was
-- chosen on validation, the one with the lowest validation ADE (what `predict --run best` uses).
-- params: $data_version
-- materialized: query
select runs.* from stg_runs as runs
join fct_selected_runs using (kind, architecture, size, target, context, physics_order, horizon, lam)
where runs.data_version = $data_version and runs.kind in ('model', 'ensemble')
order by runs.val_ade_m limit 1
