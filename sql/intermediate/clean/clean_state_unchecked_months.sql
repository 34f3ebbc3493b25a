-- grain: the months of int_positions_clean its gate has yet to pass. params: none
-- materialized: query
select unchecked
from clean_state
