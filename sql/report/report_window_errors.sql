-- grain: one row per selected run (and baseline) × Case 1 test window: that window's ADE.
-- params: $data_version
with
selected as (select * from selected_runs),
runs as (select * from runs where status = 'completed' and data_version = $data_version),
chosen as (
    select runs.run_id, runs.architecture, runs."order"
    from selected join runs using (architecture, size, "order", horizon, lam)
),
predictions as (select * from predictions semi join chosen using (run_id)),
errors as (
    select
        p.run_id,
        p.window_id,
        avg(2 * 6371000 * asin(sqrt(least(1,
            pow(sin(radians(p.lat_true - p.lat) / 2), 2)
            + cos(radians(p.lat)) * cos(radians(p.lat_true))
            * pow(sin(radians(p.lon_true - p.lon) / 2), 2)
        )))) as ade_m,
    from predictions as p
    group by all
)
select chosen.architecture, chosen."order", errors.ade_m
from errors join chosen using (run_id)
