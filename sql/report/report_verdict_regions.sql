-- grain: The calibrated regions of the verdict's model and of the best baseline, on test.
-- params: $a, $b, $c, $h, $k, $o, $s, $t
-- materialized: query
with
chosen as (
    select r.run_id, r.kind from runs as r
    join fct_selected_runs
        using (kind, architecture, size, target, context, physics_order, horizon, lam)
    semi join evaluated_runs using (run_id)
    where r.horizon = $h and (
        (r.kind = $k and r.architecture = $a and r.size = $s and r.target = $t
            and r.context = $c and r.physics_order = $o)
        or (r.kind = 'baseline' and r.architecture = $b))
)
select
    kind,
    avg(coverage_90) filter (where step = $h) as coverage_90,
    avg(coverage_50) filter (where step = $h) as coverage_50,
    avg(area_90_km2) filter (where step = $h) as area_90_km2,
    min(coverage_90) as low_90,
    max(coverage_90) as high_90,
from fct_calibration join chosen using (run_id)
group by kind
