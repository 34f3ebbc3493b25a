-- grain: one row per completed run: what stg_predictions reads. params: none
-- materialized: query
select run_id
from stg_runs
order by run_id
