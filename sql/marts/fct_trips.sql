-- grain: one row per trip. params: none
with
points as (select * from int_trips),
trips as (
    select
        trip_id,
        mmsi,
        max(ship_type) as ship_type,
        min(ts) as start_ts,
        max(ts) as end_ts,
        count(*) as n_points,
        max(gap_s) as max_gap_s,
    from points
    group by trip_id, mmsi
)
select * from trips
