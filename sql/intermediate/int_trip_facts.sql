-- grain: one row per trip of int_trips: its vessel, and whether any of its kinematics were derived. params: none
-- materialized: query
select trip_id, any_value(mmsi) as mmsi, bool_or(kinematics_derived) as kinematics_derived
from int_trips
group by trip_id
