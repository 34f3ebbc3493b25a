-- grain: every selected run setting, as the comparison plan reads it. params: none
-- materialized: query
select *
from fct_selected_runs
