-- grain: one row per physics run setting of each architecture's chosen size and target
-- (order, λ): validation ADE (the selection criterion) and test ADE, averaged over seeds.
-- params: none
with
chosen as (select * from report_architectures),
runs as (
    select * from int_evaluated_runs
    where kind = 'model' and physics_order > 0
        and (architecture, size, target, context, horizon)
        in (select (architecture, size, target, context, horizon) from chosen)
),
metrics as (select * from fct_metrics where "case" = 'case1'),
swept as (
    select
        architecture, size, target, context, physics_order, horizon, lam,
        avg(runs.val_ade_m) as val_ade_m,
        avg(metrics.ade_m) as test_ade_m,
    from runs join metrics using (run_id)
    group by all
    order by architecture, size, target, context, physics_order, horizon, lam
)
select * from swept
