-- grain: the runs row of one run id. params: $r
-- materialized: query
select *
from stg_runs
where run_id = $r
