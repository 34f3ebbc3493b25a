-- grain: one row: the model (architecture, size, target, horizon, order, λ) whose selected run
-- has the lowest validation ADE, the report's "best model". Reads no test data. params: none
-- materialized: ephemeral
with
models as (select * from fct_selected_runs where kind = 'model'),
ranked as (
    select architecture, size, target, context, horizon, physics_order, lam, val_ade_m,
    from models
    order by val_ade_m, architecture, size, target, context, physics_order
    limit 1
)
select * from ranked
