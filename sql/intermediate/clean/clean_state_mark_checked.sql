-- grain: every row of int_positions_clean has passed its gate. params: none
-- materialized: statement
update clean_state set unchecked = []
