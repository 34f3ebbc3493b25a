-- grain: the int_trips rows of the vessel-months whose rows changed since the int_trips gate
-- last passed (the others are as they were then). params: none
-- materialized: query
with
trips as (select * from int_trips),
changed as (select * from int_trips_changed)
select trips.*
from trips semi join changed
    on trips.mmsi = changed.mmsi and strftime(trips.ts, '%Y-%m') = changed.month
