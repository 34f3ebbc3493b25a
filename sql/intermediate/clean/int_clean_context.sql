-- grain: one row per vessel that has positions in the appended $months and clean rows before
-- them: its last clean row, the context its new rows are cleaned after (their gap, trip number
-- and jump state carry on from it). params: $months
-- materialized: query
with
clean as (select * from int_positions_clean),
arriving as (select distinct mmsi from stg_positions where list_contains($months, month)),
latest as (
    select mmsi, max(ts) as ts
    from clean semi join arriving using (mmsi)
    group by mmsi
),
context as (select clean.* from clean join latest using (mmsi, ts))
select * from context
