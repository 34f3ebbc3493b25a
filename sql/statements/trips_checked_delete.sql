-- grain: forgets every month the int_trips gate passed, before they are recorded again.
-- params: none
-- materialized: statement
delete from trips_checked
