-- grain: one row per clean position of a vessel in int_tracks, with its trip_id (a new trip
-- starts after a gap over the limit; gap_s and trip_seq come from int_positions_clean's pass).
-- params: none
-- materialized: view
with
positions as (select * from int_positions_clean),
tracks as (select mmsi from int_tracks),
tracked as (select positions.* from positions semi join tracks using (mmsi)),
identified as (select mmsi * 1000000 + trip_seq as trip_id, * from tracked)
select * from identified
