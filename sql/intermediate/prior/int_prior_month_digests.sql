-- grain: one row per month in which training or validation segments start: its points' count
-- and an order-free digest of them and their splits (as int_trip_digests): a month's share of
-- the traffic prior is a function of exactly these. params: $trip_points_file, $segments_file
-- materialized: query
with
held as (select segment_id, split from read_parquet($segments_file) where split <> 'test'),
points as (select * from read_parquet($trip_points_file) join held using (segment_id)),
months as (
    select segment_id, strftime(min(ts), '%Y-%m') as month from points group by segment_id
),
digests as (
    select
        month,
        count(*) as n_points,
        bit_xor(hash(segment_id, split, mmsi, ts, lat, lon, sog_mps, cog_deg)) as digest,
    from points join months using (segment_id)
    group by month
)
select * from digests order by month
