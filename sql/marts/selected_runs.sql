-- grain: one row per (architecture, size, order, horizon) of the current data version: the λ
-- with the lowest mean validation ADE over seeds. Reads no test data. params: $data_version
with
runs as (select * from runs where status = 'completed' and data_version = $data_version),
per_lambda as (
    select architecture, size, "order", horizon, lam, avg(val_ade_m) as val_ade_m, count(*) as seeds,
    from runs
    group by all
),
ranked as (
    select
        *,
        row_number() over (
            partition by architecture, size, "order", horizon order by val_ade_m, lam
        ) as rank,
    from per_lambda
)
select * exclude (rank) from ranked where rank = 1
