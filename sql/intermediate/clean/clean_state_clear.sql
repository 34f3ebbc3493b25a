-- grain: empties clean_state before its one row is written again. params: none
-- materialized: statement
delete from clean_state
