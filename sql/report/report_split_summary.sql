-- grain: The split summary as the report shows it. params: none
-- materialized: query
select *
from fct_split_summary
