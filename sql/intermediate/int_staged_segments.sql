-- grain: one row per segment of the staged trip points: its vessel and ship type, time span and
-- point count (the split comes later). params: $trip_points_file
-- materialized: query
with
points as (select * from read_parquet($trip_points_file)),
tracks as (select mmsi, ship_type from int_tracks),
segments as (
    select
        segment_id,
        any_value(mmsi) as mmsi,
        min(ts) as start_ts,
        max(ts) as end_ts,
        count(*) as points,
    from points
    group by segment_id
),
described as (
    select segment_id, mmsi, ship_type, start_ts, end_ts, points
    from segments left join tracks using (mmsi)
    order by segment_id
)
select * from described
