-- grain: one row per split and horizon: vessels, segments, points and windows. params: none
-- materialized: view
with
segments as (select * from fct_segments),
windows as (select * from fct_windows),
per_split as (
    select split, count(distinct mmsi) as vessels, count(*) as segments, sum(points) as points,
    from segments
    group by split
),
per_horizon as (
    select split, horizon_steps, count(*) as windows,
    from windows
    group by split, horizon_steps
),
summary as (
    select per_split.split, horizon_steps, vessels, segments, points, windows,
    from per_split join per_horizon using (split)
    order by
        case per_split.split when 'train' then 1 when 'validation' then 2 else 3 end,
        horizon_steps
)
select * from summary
