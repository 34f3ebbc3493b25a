-- grain: removes one data version's row, before it is published again. params: $v
-- materialized: statement
delete from data_versions where data_version = $v
