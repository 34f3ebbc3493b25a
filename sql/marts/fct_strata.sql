-- grain: one row per evaluated run (and per horizon, the baselines' oracle) × stratum of the
-- Case 1 test windows: the window's observed manoeuvre (fct_windows.manoeuvre) or its vessel's
-- ship-type group. ADE/FDE in metres with window and vessel counts. The oracle (`kind` =
-- 'oracle', run_id `oracle-baselines-h{H}`) takes, for each window, the baseline with the
-- lowest ADE there, chosen with hindsight: a ceiling for choosing the right simple rule, not a
-- competitor. params: none
with
errors as (select * from int_prediction_errors),
runs as (select run_id, kind, horizon from int_evaluated_runs),
windows as (select window_id, segment_id, manoeuvre from fct_windows),
segments as (select * from int_ship_groups),
per_window as (
    select run_id, window_id, avg(error_m) as ade_m, arg_max(error_m, step) as fde_m,
    from errors
    group by all
),
scored as (select * from per_window join runs using (run_id)),
oracle as (
    select
        'oracle-baselines-h' || horizon as run_id,
        window_id,
        min(ade_m) as ade_m,
        arg_min(fde_m, ade_m) as fde_m,
        'oracle' as kind,
        horizon,
    from scored
    where kind = 'baseline'
    group by horizon, window_id
),
labelled as (
    select every_run.*, windows.manoeuvre, segments.ship_group, segments.mmsi,
    from (select * from scored union all by name select * from oracle) as every_run
    join windows using (window_id)
    join segments using (segment_id)
),
strata as (
    select
        run_id,
        any_value(kind) as kind,
        any_value(horizon) as horizon,
        case when grouping(manoeuvre) = 0 then 'manoeuvre' else 'ship_group' end as dimension,
        coalesce(manoeuvre, ship_group) as stratum,
        count(*) as windows,
        count(distinct mmsi) as vessels,
        avg(ade_m) as ade_m,
        avg(fde_m) as fde_m,
    from labelled
    group by grouping sets ((run_id, manoeuvre), (run_id, ship_group))
)
select * from strata order by run_id, dimension, stratum
