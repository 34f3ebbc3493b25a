-- grain: removes one run's row, before its outcome is recorded again. params: $id
-- materialized: statement
delete from runs where run_id = $id
