-- grain: one row per vessel and month of int_trips whose rows differ from when its gate last
-- passed: a new month, a month cleaned again, a vessel's earlier months once it has
-- clean.min_points points. params: none
-- materialized: query
with
now as (select * from int_trips_vessel_months),
passed as (select * from trips_checked),
changed as (select mmsi, month from now anti join passed using (mmsi, month, rows, digest))
select * from changed
