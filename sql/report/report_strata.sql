-- grain: one row per chart series × stratum of the Case 1 test windows (fct_strata): the best
-- model's selected run of every physics order and each baseline (report_chosen_runs, mean over
-- seeds), and the per-window oracle of the baselines at the best model's horizon; ADE and the
-- skill against the best baseline (chosen on validation) within the same stratum, and for a
-- model its 95 % interval over vessels (fct_strata_comparisons; null below 10 vessels).
-- params: none
-- materialized: query
with
chosen as (select * from report_chosen_runs),
best as (select horizon from report_best),
config as (select * from report_architectures semi join report_best using (architecture)),
intervals as (
    select c.physics_order, c.dimension, c.stratum, c.ci_low_m, c.ci_high_m,
    from fct_strata_comparisons as c
    semi join config using (architecture, size, target, context, horizon)
    where not c.low_power
),
best_baseline as (
    select 'baseline: ' || baseline as label from fct_best_baselines semi join best using (horizon)
),
runs as (
    select chosen.kind, chosen.label, chosen.physics_order, s.dimension, s.stratum,
        avg(s.ade_m) as ade_m, any_value(s.windows) as windows, any_value(s.vessels) as vessels,
    from fct_strata as s join chosen using (run_id)
    group by all
),
oracle as (
    select 'oracle' as kind, 'oracle of the baselines' as label, null::integer as physics_order,
        dimension, stratum, ade_m, windows, vessels,
    from fct_strata semi join best using (horizon)
    where kind = 'oracle'
),
series as (select * from runs union all by name select * from oracle),
reference as (
    select dimension, stratum, ade_m as baseline_ade_m,
    from series semi join best_baseline using (label)
),
skilled as (
    select
        series.*,
        100 * (1 - series.ade_m / reference.baseline_ade_m) as skill_pct,
        -100 * intervals.ci_high_m / reference.baseline_ade_m as skill_low_pct,
        -100 * intervals.ci_low_m / reference.baseline_ade_m as skill_high_pct,
    from series
    join reference using (dimension, stratum)
    left join intervals
        on series.kind = 'model' and intervals.physics_order = series.physics_order
        and intervals.dimension = series.dimension and intervals.stratum = series.stratum
    order by dimension, stratum, series.kind desc, series.physics_order, series.label
)
select * from skilled
