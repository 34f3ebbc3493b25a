-- grain: one row per (mmsi, ts): positions that pass every rule, sentinels nulled, COG wrapped
-- into [0, 360), duplicates dropped keeping the first in a total row order. params: via
-- int_positions_flagged
with
flagged as (select * from int_positions_flagged),
kept as (select * from flagged where removal_reason is null),
cleaned as (
    select
        mmsi,
        ts,
        lat,
        lon,
        case when sog_kn = 102.3 then null else sog_kn end as sog_kn,
        case when cog_deg = 360 then null else ((cog_deg % 360) + 360) % 360 end as cog_deg,
        case when heading_deg between 0 and 359 then heading_deg end as heading_deg,
        ship_type,
        kinematics_derived,
        source,
        source_file,
    from kept
),
deduplicated as (
    select * from cleaned
    qualify row_number() over (
        partition by mmsi, ts
        order by source_file, lat, lon, sog_kn, cog_deg, heading_deg, ship_type
    ) = 1
)
select * from deduplicated
