-- grain: one row per run × test window × step: the lat/lon error in degrees, the great-circle
-- error in metres (haversine, R = 6 371 000 m) and the window's Case 2 position. params: none
-- materialized: ephemeral
with
predictions as (select * from stg_predictions),
windows as (select window_id, case2_position from fct_windows),
errors as (
    select
        p.run_id,
        p.window_id,
        p.step,
        w.case2_position,
        p.lat - p.lat_true as dlat,
        p.lon - p.lon_true as dlon,
        2 * 6371000 * asin(sqrt(least(1,
            pow(sin(radians(p.lat_true - p.lat) / 2), 2)
            + cos(radians(p.lat)) * cos(radians(p.lat_true))
            * pow(sin(radians(p.lon_true - p.lon) / 2), 2)
        ))) as error_m,
    from predictions as p
    join windows as w using (window_id)
)
select * from errors
