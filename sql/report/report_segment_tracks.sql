-- grain: one row per shown point of every segment's interpolated track, thinned evenly to
-- about $max_points points in all (each segment keeps its first and last point), with its
-- split: the report's map. params: $max_points
-- materialized: query
with
points as (select segment_id, ts, lat, lon from fct_trip_points),
segments as (select segment_id, split from fct_segments),
numbered as (
    select
        *,
        row_number() over (partition by segment_id order by ts) - 1 as i,
        count(*) over (partition by segment_id) as n,
        greatest(1, ceil((select count(*) from points) / $max_points))::bigint as stride,
    from points
),
thinned as (
    select numbered.segment_id, segments.split, numbered.i, numbered.lat, numbered.lon,
    from numbered join segments using (segment_id)
    where i % stride = 0 or i = n - 1
)
select * from thinned order by split, segment_id, i
