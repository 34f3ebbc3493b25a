-- grain: one row per step of a test window's prediction by the runs the report's charts show
-- (report_chosen_runs: the best model's physics orders and every baseline, first seed), with
-- the observed future and each prediction's region columns where the run has them: the
-- predicted tracks and regions that `vessel-pinn export` writes. params: none
-- materialized: query
with
chosen as (
    select * from report_chosen_runs
    qualify row_number() over (partition by label order by seed, run_id) = 1
),
predictions as (
    select chosen.label, chosen.kind, chosen.seed, p.*,
    from stg_predictions as p join chosen using (run_id)
)
select * from predictions order by label, window_id, step
