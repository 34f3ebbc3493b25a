-- grain: one row per chart series (the best model's orders and the baselines) × Case 1 test
-- window: that window's ADE, averaged over the series' runs (seeds). params: none
with
chosen as (select * from report_chosen_runs),
errors as (
    select run_id, window_id, avg(error_m) as ade_m,
    from prediction_errors semi join chosen using (run_id)
    group by all
),
per_series as (
    select chosen.kind, chosen.label, chosen."order", errors.window_id, avg(errors.ade_m) as ade_m,
    from errors join chosen using (run_id)
    group by all
)
select * from per_series
