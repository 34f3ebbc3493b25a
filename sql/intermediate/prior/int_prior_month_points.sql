-- grain: one row per trip point of the training and validation segments that start in $month,
-- with its segment's split, in segment and time order: what int_prior_month_part reads, the
-- same rows however many other months the version holds. params: $trip_points_file,
-- $segments_file, $month
-- materialized: query
with
held as (select segment_id, split from read_parquet($segments_file) where split <> 'test'),
points as (
    select p.segment_id, held.split, p.mmsi, p.ts, p.lat, p.lon, p.sog_mps, p.cog_deg
    from read_parquet($trip_points_file) as p join held using (segment_id)
),
starts as (
    select segment_id from points group by segment_id having strftime(min(ts), '%Y-%m') = $month
)
select * from points semi join starts using (segment_id) order by segment_id, ts
