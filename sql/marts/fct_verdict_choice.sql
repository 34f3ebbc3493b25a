-- grain: one row per horizon: the model the verdict names, chosen on validation vessel by vessel,
-- and whether it beats the best baseline there. Each candidate (a grid point's selected λ, its
-- seeds averaged, or its seed ensemble) has a validation ADE per vessel; the candidate of the
-- lowest mean over vessels is the best, and every candidate whose paired difference to it (the
-- vessels both have) is not clearly above 0 (a 95 % normal interval over vessels reaching 0, or
-- fewer than $min_vessels vessels) ties with it. Among the tied: a seed ensemble first, then the
-- fewest inputs (no context), then the lowest mean. `tied`: how many candidates tied.
-- `beats_baseline`: the chosen model's paired difference to the best baseline (fct_best_baselines)
-- over the validation vessels both have is clearly below 0 (null: the baseline has no recorded
-- validation vessels); where false, the verdict is the baseline. Reads no test data.
-- params: $z, $min_vessels
with
selected as (select * from int_selected_runs where kind != 'baseline'),
vessels as (select * from run_validation_vessels),
per_vessel as (
    select
        kind, architecture, size, target, context, physics_order, horizon, lam, mmsi,
        avg(ade_sum_m / windows) as ade_m,
    from selected join vessels using (run_id)
    group by all
),
candidates as (
    select
        kind, architecture, size, target, context, physics_order, horizon, lam,
        avg(ade_m) as vessel_ade_m, count(*) as vessels,
    from per_vessel
    group by all
),
best as (
    select * from candidates
    qualify row_number() over (
        partition by horizon
        order by vessel_ade_m, kind, architecture, size, target, context, physics_order, lam
    ) = 1
),
best_vessels as (
    select per_vessel.horizon, per_vessel.mmsi, per_vessel.ade_m
    from per_vessel
    semi join best using (kind, architecture, size, target, context, physics_order, horizon, lam)
),
paired as (
    select
        p.kind, p.architecture, p.size, p.target, p.context, p.physics_order, p.horizon, p.lam,
        avg(p.ade_m - b.ade_m) as mean_diff_m, stddev_samp(p.ade_m - b.ade_m) as sd_diff_m,
        count(*) as shared_vessels,
    from per_vessel as p join best_vessels as b using (horizon, mmsi)
    group by all
),
judged as (
    select
        candidates.*, paired.mean_diff_m, paired.shared_vessels,
        paired.mean_diff_m - $z * coalesce(paired.sd_diff_m, 0) / sqrt(paired.shared_vessels)
            as diff_low_m,
    from candidates
    join paired using (kind, architecture, size, target, context, physics_order, horizon, lam)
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
        order by kind = 'ensemble' desc, context = 'none' desc, vessel_ade_m,
            kind, architecture, size, target, context, physics_order, lam
    ) = 1
),
baseline_vessels as (
    select b.horizon, b.baseline, v.mmsi, v.ade_sum_m / v.windows as ade_m,
    from fct_best_baselines as b
    join int_selected_runs as s
        on s.kind = 'baseline' and s.architecture = b.baseline and s.horizon = b.horizon
    join vessels as v using (run_id)
),
chosen_vessels as (
    select per_vessel.horizon, per_vessel.mmsi, per_vessel.ade_m
    from per_vessel
    semi join chosen using (kind, architecture, size, target, context, physics_order, horizon, lam)
),
against_baseline as (
    select
        b.horizon, any_value(b.baseline) as baseline, count(*) as baseline_vessels,
        avg(c.ade_m - b.ade_m) as baseline_diff_m,
        avg(c.ade_m - b.ade_m) + $z * coalesce(stddev_samp(c.ade_m - b.ade_m), 0) / sqrt(count(*))
            as baseline_diff_high_m,
    from chosen_vessels as c join baseline_vessels as b using (horizon, mmsi)
    group by b.horizon
)
select
    chosen.*, against_baseline.* exclude (horizon),
    case when against_baseline.horizon is not null then
        baseline_vessels >= $min_vessels and baseline_diff_high_m < 0
    end as beats_baseline,
from chosen left join against_baseline using (horizon)
order by horizon
