-- grain: one row per order × horizon step for the best model (and the baselines), Case 1:
-- mean error in metres. params: $data_version
with
best as (select * from report_best),
selected as (select * from selected_runs),
runs as (select * from runs where status = 'completed' and data_version = $data_version),
chosen as (
    select runs.run_id, runs.architecture, runs."order"
    from selected
    join runs using (architecture, size, "order", horizon, lam)
    where (runs.architecture, runs.size, runs.horizon) in (select (architecture, size, horizon) from best)
        or (runs.architecture in ('cv', 'ctra') and runs.horizon in (select horizon from best))
),
steps as (
    select chosen.architecture, chosen."order", s.step, avg(s.error_m) as error_m,
    from metric_steps as s join chosen using (run_id)
    where s."case" = 'case1'
    group by all
    order by chosen.architecture, chosen."order", s.step
)
select * from steps
