-- grain: one row per stg_positions row, with the first cleaning rule it breaks (null: kept).
-- params: $validate_mmsi $anonymised_sources $junk_mmsi $lon_min $lon_max $lat_min $lat_max
--   $time_start $time_end $all_ship_types $ship_type_codes $require_kinematics $max_sog_kn
--   $min_sog_kn
-- materialized: ephemeral
with
positions as (select * from stg_positions),
flagged as (
    select
        *,
        case
            when
                $validate_mmsi
                and not list_contains($anonymised_sources::varchar[], source)
                and (
                    mmsi not between 201000000 and 775999999
                    or list_contains($junk_mmsi::bigint[], mmsi)
                )
                then 'invalid_mmsi'
            when lat = 91 then 'sentinel_lat'
            when lat not between -90 and 90 then 'bad_lat'
            when lon = 181 then 'sentinel_lon'
            when lon not between -180 and 180 then 'bad_lon'
            when
                lon not between $lon_min and $lon_max
                or lat not between $lat_min and $lat_max
                then 'out_of_region'
            when ts < $time_start or ts >= $time_end then 'out_of_time_range'
            when
                not $all_ship_types
                and (ship_type is null or not list_contains($ship_type_codes::integer[], ship_type))
                then 'ship_type'
            when sog_kn is null and $require_kinematics then 'missing_sog'
            when sog_kn = 102.3 then 'sentinel_sog'
            when sog_kn < 0 or sog_kn > 102.3 then 'bad_sog'
            when sog_kn > $max_sog_kn then 'fast'
            when cog_deg is null and $require_kinematics then 'missing_cog'
            when cog_deg = 360 and $require_kinematics then 'sentinel_cog'
            when cog_deg < -360 or cog_deg > 360 then 'bad_cog'
            when sog_kn < $min_sog_kn then 'slow'
        end as removal_reason,
    from positions
)
select * from flagged
