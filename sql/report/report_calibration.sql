-- grain: one row per chart series × horizon step (the best model without and with physics, and
-- the best baseline): observed coverage of the calibrated 50 % and 90 % regions on the test windows
-- and their mean areas (km²), averaged over the series' runs (seeds). params: none
-- materialized: query
with
best_baseline as (
    select baseline from fct_best_baselines where horizon in (select horizon from report_best)
),
chosen as (
    select * from report_chosen_runs
    where kind = 'model' or architecture in (select baseline from best_baseline)
),
steps as (
    select
        chosen.kind,
        chosen.label,
        chosen.physics_order,
        c.step,
        avg(c.coverage_50) as coverage_50,
        avg(c.coverage_90) as coverage_90,
        avg(c.area_90_km2) as area_90_km2,
    from fct_calibration as c join chosen using (run_id)
    group by all
    order by chosen.kind desc, chosen.physics_order, chosen.label, c.step
)
select * from steps
