-- grain: one row, the number of trip points with a NaN or infinite feature. params: none
-- materialized: query
with
points as (select * from fct_trip_points),
counted as (
    select count(*) as value
    from points
    where not (
        isfinite(lat) and isfinite(lon) and isfinite(sog_mps) and isfinite(cog_deg)
        and isfinite(accel_mps2) and isfinite(cog_rate_dps)
    )
)
select * from counted
