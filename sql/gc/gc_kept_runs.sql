-- grain: one row per run of the grid last evaluated (models, ensembles, baselines): the runs the
-- current report, `predict --run best` and the metric tables read. params: none
-- materialized: query
select run_id from evaluated_runs order by run_id
