-- grain: one row per trip of int_trips: its point count and an order-free digest of its points
-- (the exclusive or of a hash of each point): a trip's trip points are a function of exactly
-- these, so a trip whose digest is unchanged since the last prepare is not interpolated again.
-- params: none
-- materialized: query
with
points as (select * from int_trips),
digests as (
    select
        trip_id,
        count(*) as n_points,
        bit_xor(hash(mmsi, ts, lat, lon, sog_kn, cog_deg, kinematics_derived)) as digest,
    from points
    group by trip_id
)
select * from digests
