-- grain: one row per horizon: the baseline with the lowest validation ADE, the one every
-- model's skill is measured against (chosen without test data). params: none
with
baselines as (select * from fct_selected_runs where kind = 'baseline'),
ranked as (
    select
        horizon,
        architecture as baseline,
        val_ade_m,
        row_number() over (partition by horizon order by val_ade_m, architecture) as rank,
    from baselines
)
select * exclude (rank) from ranked where rank = 1
