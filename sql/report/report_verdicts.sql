-- grain: Per horizon: the model chosen on validation (fct_verdict_choice's, vessel by vessel;
-- where it has none, as for runs from before it, the lowest validation ADE), or the best baseline
-- where that model does not beat it clearly on validation; and how many models beat the best
-- baseline on test. params: none
-- materialized: query
with
results as (select * from fct_results where "case" = 'case1'),
models as (select * from results where kind != 'baseline'),
choice as (select * from fct_verdict_choice),
chosen_model as (
    select models.* from models
    left join choice as c on c.horizon = models.horizon and c.kind = models.kind
        and c.architecture = models.architecture and c.size = models.size
        and c.target = models.target and c.context is not distinct from models.context
        and c.physics_order = models.physics_order and c.lam = models.lam
    qualify row_number() over (
        partition by models.horizon order by c.horizon is null, models.val_ade_m, models.ade_m
    ) = 1
),
fallback as (
    select results.* from results
    join choice as c on c.horizon = results.horizon and results.kind = 'baseline'
        and results.architecture = c.baseline
    where not coalesce(c.beats_baseline, true)
),
best as (
    select * from fallback
    union all by name
    select * from chosen_model where horizon not in (select horizon from fallback)
),
beating as (
    select horizon, count(*) filter (where skill_pct > 0) as beating, count(*) as models,
    from models
    group by horizon
)
select best.*, beating.beating, beating.models from best join beating using (horizon)
order by horizon
