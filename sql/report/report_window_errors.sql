-- grain: one row per selected run (and baseline) × Case 1 test window: that window's ADE.
-- params: $data_version
with
selected as (select * from selected_runs),
runs as (select * from runs where status = 'completed' and data_version = $data_version),
chosen as (
    select runs.run_id, runs.architecture, runs."order"
    from selected join runs using (architecture, size, "order", horizon, lam)
),
errors as (
    select run_id, window_id, avg(error_m) as ade_m,
    from prediction_errors semi join chosen using (run_id)
    group by all
)
select chosen.architecture, chosen."order", errors.ade_m
from errors join chosen using (run_id)
