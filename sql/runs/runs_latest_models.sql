-- grain: one row per completed model run, oldest first (a later row of a grid point replaces an earlier). params: none
-- materialized: query
select *
from stg_runs
where kind = 'model'
order by finished_at
