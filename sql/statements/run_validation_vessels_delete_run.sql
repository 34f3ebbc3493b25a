-- grain: removes one run's validation vessels, before they are recorded again. params: $id
-- materialized: statement
delete from run_validation_vessels where run_id = $id
