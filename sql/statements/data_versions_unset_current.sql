-- grain: no data version is current (inside publish's transaction, before one is). params: none
-- materialized: statement
update data_versions set is_current = false
