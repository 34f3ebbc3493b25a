-- grain: one row per evaluated run (every seed) of the λ selected on validation for its
-- (kind, architecture, size, target, context, physics_order, horizon): the run's columns, and the
-- selection's mean validation ADE over seeds as `selected_val_ade_m`. params: none
-- materialized: ephemeral
with
selected as (select * from fct_selected_runs),
runs as (select * from int_evaluated_runs),
chosen as (
    select runs.*, selected.val_ade_m as selected_val_ade_m,
    from selected
    join runs using (kind, architecture, size, target, context, physics_order, horizon, lam)
)
select * from chosen
