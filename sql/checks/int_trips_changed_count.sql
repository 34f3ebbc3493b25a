-- grain: one row, the number of vessel-months of int_trips changed since its gate passed.
-- params: none
-- materialized: query
select count(*) as value from int_trips_changed
