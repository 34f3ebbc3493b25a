-- grain: one row per split and horizon: vessels, segments, points and windows, the split's time
-- span, and how many of its vessels also have segments in another split (0 in a vessel split).
-- params: none
-- materialized: view
with
segments as (select * from fct_segments),
windows as (select * from fct_windows),
vessel_splits as (select mmsi, count(distinct split) as splits from segments group by mmsi),
per_split as (
    select
        split,
        count(distinct mmsi) as vessels,
        count(*) as segments,
        sum(points) as points,
        min(start_ts) as first_ts,
        max(end_ts) as last_ts,
        count(distinct case when splits > 1 then mmsi end) as shared_vessels,
    from segments join vessel_splits using (mmsi)
    group by split
),
per_horizon as (
    select split, horizon_steps, count(*) as windows,
    from windows
    group by split, horizon_steps
),
summary as (
    select
        per_split.split,
        horizon_steps,
        vessels,
        segments,
        points,
        windows,
        first_ts,
        last_ts,
        shared_vessels,
    from per_split join per_horizon using (split)
    order by
        case per_split.split when 'train' then 1 when 'validation' then 2 else 3 end,
        horizon_steps
)
select * from summary
