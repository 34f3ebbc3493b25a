-- grain: one row per clean position of a kept vessel, with its trip: a new trip starts where
-- consecutive points are more than $trip_gap_s seconds apart. params: $trip_gap_s
with
positions as (select * from int_positions_clean),
tracks as (select mmsi from int_tracks),
tracked as (select positions.* from positions semi join tracks using (mmsi)),
gaps as (
    select
        *,
        epoch(ts - lag(ts) over by_time) as gap_s,
    from tracked
    window by_time as (partition by mmsi order by ts)
),
numbered as (
    select
        * exclude (gap_s),
        sum(case when gap_s is null or gap_s > $trip_gap_s then 1 else 0 end)
            over (partition by mmsi order by ts rows unbounded preceding)::integer as trip_seq,
        case when gap_s <= $trip_gap_s then gap_s end as gap_s,
    from gaps
),
identified as (
    select
        mmsi * 1000000 + trip_seq as trip_id,
        *,
    from numbered
)
select * from identified
