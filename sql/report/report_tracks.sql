-- grain: one row per shown test window × series × step: observed positions and the best
-- model's predictions without and with physics (middle windows of four test segments).
-- params: $data_version
with
best as (select * from report_best),
selected as (select * from selected_runs),
runs as (select * from runs where status = 'completed' and data_version = $data_version),
chosen as (
    select runs.run_id, runs."order"
    from selected join runs using (architecture, size, "order", horizon, lam)
    where (runs.architecture, runs.size, runs.horizon) in (select (architecture, size, horizon) from best)
),
no_physics as (select run_id from chosen where "order" = 0 limit 1),
physics as (
    select chosen.run_id from chosen join fct_results as r on r."order" = chosen."order"
    where chosen."order" > 0 and r."case" = 'case1'
        and (r.architecture, r.size, r.horizon) in (select (architecture, size, horizon) from best)
    order by r.ade_m limit 1
),
shown as (
    select window_id from fct_windows
    where split = 'test' and case2_position = 'middle'
        and horizon_steps in (select horizon from best)
    order by segment_id limit 4
),
predictions as (select * from predictions semi join shown using (window_id)),
observed as (
    select distinct window_id, 'observed' as series, step, lat_true as lat, lon_true as lon,
    from predictions semi join no_physics using (run_id)
),
without as (
    select window_id, 'no physics' as series, step, lat, lon,
    from predictions semi join no_physics using (run_id)
),
with_physics as (
    select window_id, 'with physics' as series, step, lat, lon,
    from predictions semi join physics using (run_id)
),
tracks as (
    select * from observed union all select * from without union all select * from with_physics
)
select * from tracks
