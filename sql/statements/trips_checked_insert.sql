-- grain: every vessel-month of int_trips as it is when its gate passes (the temp view
-- int_trips_vessel_months). params: none
-- materialized: statement
insert into trips_checked select mmsi, month, rows, digest from int_trips_vessel_months
