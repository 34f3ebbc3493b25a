-- grain: the run being recorded, from the registered one-row frame new_run (columns by name). params: none
-- materialized: statement
insert into runs by name select * from new_run
