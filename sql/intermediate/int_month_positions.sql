-- grain: one row per archive month: every report ingested for it. params: none
-- materialized: query
with
positions as (select month from stg_positions),
counted as (select month, count(*) as positions from positions group by month)
select * from counted order by month
