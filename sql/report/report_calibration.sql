-- grain: one row per chart series × horizon step (the best model without and with physics, and
-- the baselines): observed coverage of the calibrated 50 % and 90 % regions on the test windows
-- and their mean areas (km²), averaged over the series' runs (seeds). params: none
-- materialized: query
with
chosen as (select * from report_chosen_runs),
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
