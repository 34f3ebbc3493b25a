-- grain: Per horizon: the model chosen on validation, and how many models beat the best
-- baseline. params: none
-- materialized: query
with
results as (select * from fct_results where "case" = 'case1'),
models as (select * from results where kind != 'baseline'),
best as (
    select * from models
    qualify row_number() over (partition by horizon order by val_ade_m, ade_m) = 1
),
beating as (
    select horizon, count(*) filter (where skill_pct > 0) as beating, count(*) as models,
    from models
    group by horizon
)
select best.*, beating.beating, beating.models from best join beating using (horizon)
order by horizon
