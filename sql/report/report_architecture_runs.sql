-- grain: one row per run of each architecture's chosen size and target (every physics order,
-- the λ selected on validation, every seed; not their seed ensembles) and of every baseline at
-- that horizon, labelled for the per-architecture charts. params: none
-- materialized: ephemeral
with
chosen as (select * from report_architectures),
runs as (select * from int_selected_runs),
picked as (
    select
        runs.run_id, runs.kind, runs.architecture, runs.physics_order, runs.lam, runs.seed,
        case runs.physics_order when 0 then 'no physics' when 1 then 'first order'
            else 'second order' end as order_label,
    from runs
    where runs.horizon in (select horizon from chosen)
        and (
            runs.kind = 'baseline'
            or (runs.kind = 'model' and (runs.architecture, runs.size, runs.target, runs.context)
                in (select (architecture, size, target, context) from chosen))
        )
)
select * from picked
