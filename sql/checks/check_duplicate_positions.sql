-- grain: one row, the number of (mmsi, ts) keys that occur more than once. params: none
-- materialized: query
with
positions as (select * from int_positions_clean),
counted as (select count(*) - count(distinct (mmsi, ts)) as value from positions)
select * from counted
