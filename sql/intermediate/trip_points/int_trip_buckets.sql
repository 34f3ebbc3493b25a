-- grain: one row per point of the int_trips trips listed in `trips_to_build` (registered by
-- tasks/prepare/trip_points/buckets.py), time in seconds, with its vessel's bucket (a hash of the MMSI
-- modulo $buckets): what the trip-points tasks read, bucket by bucket. params: $buckets
-- materialized: query
with
points as (select * from int_trips),
todo as (select trip_id from trips_to_build),
bucketed as (
    select
        hash(mmsi) % $buckets as bucket,
        trip_id,
        mmsi,
        epoch_us(ts) / 1e6 as t_s,
        lat,
        lon,
        sog_kn,
        cog_deg,
        kinematics_derived,
    from points semi join todo using (trip_id)
)
select * from bucketed
