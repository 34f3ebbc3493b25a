-- grain: one row per run × horizon step: on every test window (Case 1), the observed coverage of
-- the calibrated 50 % and 90 % prediction regions (nominal 0.5 and 0.9), their mean areas (km²)
-- and the mean negative log-likelihood of the predicted Gaussian (nats, metres). params: none
with
scores as (select * from int_region_scores),
runs as (select run_id from int_evaluated_runs),
steps as (
    select
        run_id,
        step,
        count(*) as windows,
        avg(in_50::double) as coverage_50,
        avg(in_90::double) as coverage_90,
        avg(area_50_km2) as area_50_km2,
        avg(area_90_km2) as area_90_km2,
        avg(nll) as nll,
    from scores
    semi join runs using (run_id)
    group by run_id, step
)
select * from steps order by run_id, step
