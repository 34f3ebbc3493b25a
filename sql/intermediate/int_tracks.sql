-- grain: one row per vessel with at least $min_points clean positions. params: $min_points
with
positions as (select * from int_positions_clean),
vessels as (
    select
        mmsi,
        max(ship_type) as ship_type,
        count(*) as n_points,
        min(ts) as first_ts,
        max(ts) as last_ts,
    from positions
    group by mmsi
    having count(*) >= $min_points
)
select * from vessels
