-- grain: one row per completed run of the grid last evaluated (models and baselines), as in
-- `runs`; `evaluated_runs` lists that grid's run ids. params: none
-- materialized: ephemeral
with
runs as (select * from stg_runs),
evaluated as (select * from evaluated_runs),
kept as (select runs.* from runs semi join evaluated using (run_id))
select * from kept
