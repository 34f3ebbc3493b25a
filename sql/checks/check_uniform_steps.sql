-- grain: one row, the number of consecutive points of a segment not exactly $step_s apart.
-- params: $step_s
-- materialized: query
with
points as (select * from fct_trip_points),
steps as (
    select epoch(ts - lag(ts) over (partition by segment_id order by ts)) as step_s from points
),
counted as (select count(*) as value from steps where abs(step_s - $step_s) > 1e-3)
select * from counted
