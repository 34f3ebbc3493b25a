-- grain: one row per horizon: the model the verdict names, chosen on validation with intervals over
-- vessels, and whether it beats the best baseline there. Each candidate (a grid point's selected
-- λ, its seeds averaged, or its seed ensemble) has a validation ADE per vessel; its validation ADE
-- is their mean weighted by windows, and the lowest is the best. A candidate ties with it unless
-- its paired difference (the vessels both have, weighted by windows) is clearly above 0: a 95 %
-- normal interval whose standard error is clustered by vessel (a vessel's windows move together),
-- with at least $min_vessels vessels (`effective`: (Σ w)² / Σ w², shown, not used: where one
-- vessel holds most windows it is about 1, and the clustered interval is then optimistic). Among the tied: a seed ensemble first, then the fewest
-- inputs (no context), then the lowest validation ADE. `tied`: how many candidates tied.
-- `beats_baseline`: the chosen model's paired difference to the best baseline (fct_best_baselines)
-- is clearly below 0 the same way (null: the baseline has no recorded validation vessels); where
-- false, the verdict is the baseline. Reads no test data. params: $z, $min_vessels
with
selected as (select * from int_selected_runs where kind != 'baseline'),
vessels as (select * from run_validation_vessels),
per_vessel as (
    select
        kind, architecture, size, target, context, physics_order, horizon, lam, mmsi,
        avg(ade_sum_m / windows) as ade_m, avg(windows) as windows,
    from selected join vessels using (run_id)
    group by all
),
candidates as (
    select
        kind, architecture, size, target, context, physics_order, horizon, lam,
        sum(ade_m * windows) / sum(windows) as val_ade_m, count(*) as vessels,
    from per_vessel
    group by all
),
best as (
    select * from candidates
    qualify row_number() over (
        partition by horizon
        order by val_ade_m, kind, architecture, size, target, context, physics_order, lam
    ) = 1
),
best_vessels as (
    select per_vessel.horizon, per_vessel.mmsi, per_vessel.ade_m, per_vessel.windows
    from per_vessel
    semi join best using (kind, architecture, size, target, context, physics_order, horizon, lam)
),
diffs as (
    select
        p.kind, p.architecture, p.size, p.target, p.context, p.physics_order, p.horizon, p.lam,
        p.ade_m - b.ade_m as diff_m, (p.windows + b.windows) / 2 as weight,
    from per_vessel as p join best_vessels as b using (horizon, mmsi)
),
paired as (
    select
        kind, architecture, size, target, context, physics_order, horizon, lam,
        sum(weight * diff_m) / sum(weight) as mean_diff_m, sum(weight) as weights,
        count(*) as shared_vessels, sum(weight) * sum(weight) / sum(weight * weight) as effective,
    from diffs
    group by all
),
spread as (
    select
        kind, architecture, size, target, context, physics_order, horizon, lam,
        sqrt(
            sum((weight * (diff_m - mean_diff_m)) * (weight * (diff_m - mean_diff_m)))
            * count(*) / greatest(count(*) - 1, 1)
        ) / any_value(weights) as se_m,
    from diffs join paired using (kind, architecture, size, target, context, physics_order, horizon, lam)
    group by all
),
judged as (
    select
        candidates.*, paired.mean_diff_m, paired.shared_vessels, paired.effective,
        paired.mean_diff_m - $z * spread.se_m as diff_low_m,
    from candidates
    join paired using (kind, architecture, size, target, context, physics_order, horizon, lam)
    join spread using (kind, architecture, size, target, context, physics_order, horizon, lam)
),
tied as (
    select * from judged
    where shared_vessels < $min_vessels or diff_low_m <= 0
),
chosen as (
    select *, count(*) over (partition by horizon) as tied,
    from tied
    qualify row_number() over (
        partition by horizon
        order by kind = 'ensemble' desc, context = 'none' desc, val_ade_m,
            kind, architecture, size, target, context, physics_order, lam
    ) = 1
),
baseline_vessels as (
    select b.horizon, b.baseline, v.mmsi, v.ade_sum_m / v.windows as ade_m, v.windows,
    from fct_best_baselines as b
    join int_selected_runs as s
        on s.kind = 'baseline' and s.architecture = b.baseline and s.horizon = b.horizon
    join vessels as v using (run_id)
),
chosen_vessels as (
    select per_vessel.horizon, per_vessel.mmsi, per_vessel.ade_m, per_vessel.windows
    from per_vessel
    semi join chosen using (kind, architecture, size, target, context, physics_order, horizon, lam)
),
baseline_diffs as (
    select
        b.horizon, b.baseline, c.ade_m - b.ade_m as diff_m, (c.windows + b.windows) / 2 as weight,
    from chosen_vessels as c join baseline_vessels as b using (horizon, mmsi)
),
baseline_paired as (
    select
        horizon, any_value(baseline) as baseline, count(*) as baseline_vessels,
        sum(weight * diff_m) / sum(weight) as baseline_diff_m, sum(weight) as weights,
        sum(weight) * sum(weight) / sum(weight * weight) as baseline_effective,
    from baseline_diffs
    group by horizon
),
against_baseline as (
    select
        horizon, any_value(baseline_paired.baseline) as baseline,
        any_value(baseline_vessels) as baseline_vessels,
        any_value(baseline_effective) as baseline_effective,
        any_value(baseline_diff_m) as baseline_diff_m,
        any_value(baseline_diff_m) + $z * sqrt(
            sum((weight * (diff_m - baseline_diff_m)) * (weight * (diff_m - baseline_diff_m)))
            * count(*) / greatest(count(*) - 1, 1)
        ) / any_value(weights) as baseline_diff_high_m,
    from baseline_diffs join baseline_paired using (horizon)
    group by horizon
)
select
    chosen.*, against_baseline.* exclude (horizon),
    case when against_baseline.horizon is not null then
        baseline_vessels >= $min_vessels and baseline_diff_high_m < 0
    end as beats_baseline,
from chosen left join against_baseline using (horizon)
order by horizon
