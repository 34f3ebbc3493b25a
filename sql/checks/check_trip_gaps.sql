-- grain: one row, the number of consecutive points of one trip more than $trip_gap_s apart,
-- recomputed from ts (independent of int_trips.gap_s). params: $trip_gap_s
-- materialized: query
with
points as (select * from int_trips),
gaps as (
    select epoch(ts - lag(ts) over (partition by trip_id order by ts)) as gap_s from points
),
counted as (select count(*) as value from gaps where gap_s > $trip_gap_s)
select * from counted
