-- grain: one row, the number of pairs of splits of a time split where the earlier one's last
-- point is not before the later one's first (0 for a vessel split). Train ranks 0, test 2, and
-- validation $validation_rank: 1 with months of its own, 0 when it shares train's months.
-- params: $time_split, $validation_rank
-- materialized: query
with
segments as (select * from fct_segments where $time_split),
ranked as (
    select
        case split when 'train' then 0 when 'validation' then $validation_rank else 2 end as rank,
        start_ts,
        end_ts,
    from segments
),
spans as (select rank, min(start_ts) as first_ts, max(end_ts) as last_ts from ranked group by rank),
overlapping as (
    select count(*) as value
    from spans as earlier join spans as later
        on earlier.rank < later.rank and earlier.last_ts >= later.first_ts
)
select * from overlapping
