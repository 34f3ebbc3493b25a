-- grain: The evaluated runs, each naming one trained model: what a report shows. params: none
-- materialized: query
select run_id
from evaluated_runs
order by run_id
