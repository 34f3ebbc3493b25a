-- grain: one row per interpolated point of a test segment, in time order: the test tracks that
-- `vessel-pinn export` writes as one line per segment. params: none
-- materialized: query
with
segments as (select segment_id, mmsi, start_ts, end_ts from fct_segments where split = 'test'),
points as (select segment_id, ts, lat, lon from fct_trip_points)
select segments.*, points.ts, points.lat, points.lon
from points join segments using (segment_id)
order by segment_id, ts
