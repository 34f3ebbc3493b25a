-- grain: one row per (kind, architecture, size, target, context, physics_order, horizon, case): the test metrics
-- of the λ selected on validation, averaged over seeds, with the ADE change against no physics
-- and the skill against the best baseline (chosen on validation); `members`: the seeds a seed
-- ensemble (kind 'ensemble') averages. params: none
with
selected as (select * from int_selected_runs),
metrics as (select * from fct_metrics),
best_baselines as (select * from fct_best_baselines),
chosen as (
    select
        run_id, kind, architecture, size, target, context, physics_order, horizon, lam,
        selected_val_ade_m as val_ade_m, len(seeds) as members,
    from selected
),
averaged as (
    select
        chosen.kind, chosen.architecture, chosen.size, chosen.target, chosen.context,
        chosen.physics_order,
        chosen.horizon, chosen.lam, metrics."case",
        avg(metrics.ade_m) as ade_m, avg(metrics.ade_std_m) as ade_std_m,
        avg(metrics.fde_m) as fde_m, avg(metrics.fde_std_m) as fde_std_m,
        avg(metrics.mae_lat) as mae_lat, avg(metrics.mae_lon) as mae_lon,
        avg(metrics.mse_lat) as mse_lat, avg(metrics.mse_lon) as mse_lon,
        any_value(metrics.windows) as windows, count(*) as seeds,
        any_value(chosen.val_ade_m) as val_ade_m, max(chosen.members) as members,
    from chosen join metrics using (run_id)
    group by all
),
compared as (
    select
        a.*,
        case when a.kind != 'baseline' then 100 * (none.ade_m - a.ade_m) / none.ade_m end
            as ade_reduction_pct,
    from averaged as a
    left join averaged as none
        on none.kind = a.kind and none.architecture = a.architecture and none.size = a.size
        and none.target = a.target and none.context = a.context and none.horizon = a.horizon and none."case" = a."case"
        and none.physics_order = 0
),
skilled as (
    select
        c.*,
        b.baseline as best_baseline,
        base.ade_m as best_baseline_ade_m,
        base.fde_m as best_baseline_fde_m,
        100 * (1 - c.ade_m / base.ade_m) as skill_pct,
    from compared as c
    left join best_baselines as b on b.horizon = c.horizon
    left join averaged as base
        on base.kind = 'baseline' and base.architecture = b.baseline
        and base.horizon = c.horizon and base."case" = c."case"
)
select * from skilled
