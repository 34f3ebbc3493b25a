-- grain: the one row of clean_state: the settings, inputs and months int_positions_clean reflects. params: none
-- materialized: query
select settings, shas, months
from clean_state
