-- grain: one row per (kind, architecture, size, target, context, physics_order, horizon) of the evaluated grid:
-- the λ with the lowest mean validation ADE over seeds. Reads no test data. params: none
with
runs as (select * from int_evaluated_runs),
per_lambda as (
    select
        kind, architecture, size, target, context, physics_order, horizon, lam,
        avg(val_ade_m) as val_ade_m, count(*) as seeds,
    from runs
    group by all
),
ranked as (
    select
        *,
        row_number() over (
            partition by kind, architecture, size, target, context, physics_order, horizon
            order by val_ade_m, lam
        ) as rank,
    from per_lambda
)
select * exclude (rank) from ranked where rank = 1
