-- grain: one row per selected run (the λ chosen on validation, every seed, models and
-- baselines) × test window: its ADE and FDE in metres, its vessel, its manoeuvre and ship-type
-- group, and whether it is a Case 2 window, keyed for pairing runs. params: none
-- materialized: query
with
selected as (select * from int_selected_runs),
errors as (select * from int_prediction_errors),
windows as (select window_id, segment_id, manoeuvre from fct_windows),
segments as (select * from int_ship_groups),
chosen as (
    select run_id, kind, architecture, size, target, context, physics_order, horizon, lam, seed,
    from selected
),
per_window as (
    select
        run_id,
        window_id,
        any_value(case2_position) is not null as in_case2,
        avg(error_m) as ade_m,
        arg_max(error_m, step) as fde_m,
    from errors semi join chosen using (run_id)
    group by all
),
keyed as (
    select
        chosen.* exclude (run_id),
        segments.mmsi,
        windows.manoeuvre,
        segments.ship_group,
        per_window.*,
    from per_window
    join chosen using (run_id)
    join windows using (window_id)
    join segments using (segment_id)
)
select * from keyed order by run_id, window_id
