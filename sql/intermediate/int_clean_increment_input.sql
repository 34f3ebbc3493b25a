-- grain: one row per archived position of the appended $months, plus each arriving vessel's
-- context row (`context_rows`, registered by tasks/prepare/clean/clean_increment.py): what the
-- cleaning stage reads, as a temporary `stg_positions`, when it cleans only those months.
-- params: $months
-- materialized: query
with
appended as (
    select * from warehouse.main.stg_positions where list_contains($months, month)
),
context as (select * from context_rows),
combined as (select * from appended union all by name select * from context)
select * from combined
