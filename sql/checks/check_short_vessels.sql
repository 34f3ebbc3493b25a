-- grain: one row, the number of vessels in int_trips with fewer than $min_points points.
-- params: $min_points
-- materialized: query
with
points as (select * from int_trips),
vessels as (select mmsi, count(*) as n_points from points group by mmsi),
counted as (select count(*) as value from vessels where n_points < $min_points)
select * from counted
