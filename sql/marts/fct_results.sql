-- grain: one row per (architecture, size, order, horizon, case): the test metrics of the
-- λ selected on validation, averaged over seeds, with the ADE change against no physics.
-- params: $data_version
with
selected as (select * from selected_runs),
runs as (select * from runs where status = 'completed' and data_version = $data_version),
metrics as (select * from metrics),
chosen as (
    select runs.run_id, selected.*
    from selected
    join runs using (architecture, size, "order", horizon, lam)
),
averaged as (
    select
        chosen.architecture, chosen.size, chosen."order", chosen.horizon, chosen.lam,
        metrics."case",
        avg(metrics.ade_m) as ade_m, avg(metrics.ade_std_m) as ade_std_m,
        avg(metrics.fde_m) as fde_m, avg(metrics.fde_std_m) as fde_std_m,
        avg(metrics.mae_lat) as mae_lat, avg(metrics.mae_lon) as mae_lon,
        avg(metrics.mse_lat) as mse_lat, avg(metrics.mse_lon) as mse_lon,
        any_value(metrics.windows) as windows, count(*) as seeds,
    from chosen join metrics using (run_id)
    group by all
),
compared as (
    select
        a.*,
        100 * (none.ade_m - a.ade_m) / none.ade_m as ade_reduction_pct,
    from averaged as a
    left join averaged as none
        on none.architecture = a.architecture and none.size = a.size
        and none.horizon = a.horizon and none."case" = a."case" and none."order" = 0
)
select * from compared
