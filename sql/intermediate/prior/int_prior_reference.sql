-- grain: one row: the latitude (whole degrees) the traffic grid is true at, the median latitude
-- of the training split's trip points; every fold's prior shares it. params: $trip_points_file,
-- $segments_file
-- materialized: query
with
training as (select segment_id from read_parquet($segments_file) where split = 'train'),
points as (select lat from read_parquet($trip_points_file) semi join training using (segment_id))
select coalesce(round(median(lat)), 0.0) as ref_lat from points
