-- grain: one row per (mmsi, ts): positions that pass every rule, sentinels nulled, COG wrapped
-- into [0, 360), duplicates dropped (the first in the order of the kept columns is kept), and
-- each point's gap to the previous one, trip number and implied speed from it (great circle,
-- R = 6 371 000 m / gap, in knots), all from one sort by vessel and time. The `source` and
-- `source_file` strings are projected away before the sort: carried through it they cost a
-- quarter of the stage, and nothing after it reads them (stg_positions keeps them).
-- tasks/prepare/clean/jumps.py then removes the fixes whose implied speed from the previous kept fix exceeds
-- $max_sog_kn.
-- params: $trip_gap_s (and those of int_positions_flagged)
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
    from kept
),
ordered as (
    select
        *,
        lag(ts) over (
            partition by mmsi
            order by ts, lat, lon, sog_kn, cog_deg, heading_deg, ship_type, kinematics_derived
        ) as previous_ts,
    from cleaned
),
deduplicated as (
    select
        * exclude (previous_ts),
        case
            when epoch(ts - previous_ts) <= $trip_gap_s then epoch(ts - previous_ts)
        end as gap_s,
    from ordered
    where previous_ts is distinct from ts
),
segmented as (
    select
        *,
        sum(case when gap_s is null then 1 else 0 end) over (
            partition by mmsi order by ts rows unbounded preceding
        )::integer as trip_seq,
        lag(lat) over (partition by mmsi order by ts) as previous_lat,
        lag(lon) over (partition by mmsi order by ts) as previous_lon,
    from deduplicated
),
paced as (
    select
        * exclude (previous_lat, previous_lon),
        case
            when gap_s is not null
                then 2 * 6371000 * asin(sqrt(least(1,
                    pow(sin(radians(lat - previous_lat) / 2), 2)
                    + cos(radians(previous_lat)) * cos(radians(lat))
                    * pow(sin(radians(lon - previous_lon) / 2), 2)
                ))) / gap_s * 3600 / 1852
        end as implied_kn,
    from segmented
)
select * from paced
