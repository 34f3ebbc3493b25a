-- grain: the validation vessels of the run being recorded, from the registered frame
-- new_validation_vessels. params: none
-- materialized: statement
insert into run_validation_vessels by name select * from new_validation_vessels
