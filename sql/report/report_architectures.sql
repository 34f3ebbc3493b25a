-- grain: one row per architecture: its size and target with the lowest validation ADE (over
-- every physics order) at the best model's horizon — where the report asks whether physics
-- helped. Reads no test data. params: none
-- materialized: ephemeral
with
best as (select * from report_best),
models as (select * from fct_selected_runs where kind = 'model'),
ranked as (
    select architecture, size, target, context, horizon,
    from models
    where horizon in (select horizon from best)
    qualify row_number() over (
        partition by architecture order by val_ade_m, size, target, context, physics_order
    ) = 1
)
select * from ranked
