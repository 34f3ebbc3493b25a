-- grain: The data-quality gates that failed. params: none
-- materialized: query
select distinct gate
from quality_results
where not success
order by gate
