-- grain: one row, the number of (segment, horizon) pairs whose window count is not
-- greatest(points − $input_steps − horizon + 1, 0). params: $input_steps
-- materialized: query
with
segments as (select * from fct_segments),
windows as (select * from fct_windows),
horizons as (select distinct horizon_steps from windows),
expected as (
    select
        segment_id,
        horizon_steps,
        greatest(points - $input_steps - horizon_steps + 1, 0) as expected,
    from segments cross join horizons
),
actual as (select segment_id, horizon_steps, count(*) as actual from windows group by all),
compared as (
    select count(*) as value
    from expected left join actual using (segment_id, horizon_steps)
    where expected <> coalesce(actual, 0)
)
select * from compared
