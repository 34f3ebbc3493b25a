-- grain: one row per box of the per-window chart (each architecture's chosen size and target
-- × physics order, and each baseline) × Case 1 test window: that window's ADE, averaged over
-- the runs' seeds. params: none
with
chosen as (select * from report_architecture_runs),
errors as (
    select run_id, window_id, avg(error_m) as ade_m,
    from int_prediction_errors semi join chosen using (run_id)
    group by all
),
per_box as (
    select
        chosen.kind, chosen.architecture, chosen.physics_order, chosen.order_label, errors.window_id,
        avg(errors.ade_m) as ade_m,
    from errors join chosen using (run_id)
    group by all
)
select * from per_box
