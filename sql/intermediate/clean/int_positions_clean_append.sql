-- grain: appends the months cleaned in temp.int_positions_clean, each vessel's trips numbered on from its last kept fix before them (the registered context_rows). params: none
-- materialized: statement
insert into warehouse.main.int_positions_clean by name
select new.* replace (new.trip_seq + coalesce(context.trip_seq - 1, 0) as trip_seq)
from temp.int_positions_clean as new left join context_rows as context using (mmsi)
where new.ts > coalesce(context.ts, '-infinity'::timestamp)
