-- grain: removes one run's epochs, before they are recorded again. params: $id
-- materialized: statement
delete from run_epochs where run_id = $id
