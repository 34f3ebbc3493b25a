-- grain: one row per clean position of a vessel with at least one step faster than $max_sog_kn
-- from the fix before it, in vessel and time order: what tasks/prepare/clean/jumps.py scans for jumps.
-- params: $max_sog_kn
-- materialized: query
with
positions as (select * from int_positions_clean),
suspects as (select distinct mmsi from positions where implied_kn > $max_sog_kn),
candidates as (
    select mmsi, ts, lat, lon
    from positions
    semi join suspects using (mmsi)
    order by mmsi, ts
)
select * from candidates
