-- grain: one row per run the report's per-step and track charts show: the best model's
-- selected run of every physics order (its architecture's chosen size and target, at its
-- horizon) and every baseline at that horizon, each labelled for the charts (the best model
-- is named in their titles). params: none
-- materialized: ephemeral
with
best as (select * from report_best),
runs as (select * from report_architecture_runs),
chosen as (
    select
        run_id, kind, architecture, physics_order, lam, seed,
        case
            when kind = 'baseline' then 'baseline: ' || architecture
            when physics_order = 0 then 'no physics'
            else order_label || ', λ ' || lam
        end as label,
    from runs
    where kind = 'baseline' or architecture in (select architecture from best)
)
select * from chosen
