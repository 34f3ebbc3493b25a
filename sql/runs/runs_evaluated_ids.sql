-- grain: one row per completed run of the grid last evaluated (its models and baselines): what
-- stg_predictions reads once a grid was evaluated. params: none
-- materialized: query
select run_id
from int_evaluated_runs
order by run_id
