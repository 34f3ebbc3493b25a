-- grain: one row per horizon: the model the verdict names, chosen on validation vessel by vessel.
-- Each candidate (a grid point's selected λ, its seeds averaged, or its seed ensemble) has a
-- validation ADE per vessel; the candidate of the lowest mean over vessels is the best, and every
-- candidate whose paired difference to it (the vessels both have) is not clearly above 0 (a 95 %
-- normal interval over vessels reaching 0, or fewer than $min_vessels vessels) ties with it.
-- Among the tied: a seed ensemble first, then the fewest inputs (no context), then the lowest
-- mean. `tied`: how many candidates tied. Reads no test data. params: $z, $min_vessels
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
)
select * from chosen order by horizon
