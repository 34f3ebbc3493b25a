-- grain: the epochs of the run being recorded, from the registered frame new_epochs. params: none
-- materialized: statement
insert into run_epochs by name select * from new_epochs
