-- grain: one row per cleaning rule that removed rows (null reason: rows kept). params: via
-- int_positions_flagged
-- materialized: query
with
flagged as (select * from int_positions_flagged),
counted as (select removal_reason, count(*) as rows from flagged group by all)
select * from counted
