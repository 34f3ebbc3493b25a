-- grain: one row per run the report's charts show: the best model's selected run of every
-- physics order (same architecture, size, target, horizon) and every baseline at that horizon,
-- each labelled for the charts (the best model is named in their titles). params: none
-- materialized: ephemeral
with
best as (select * from report_best),
selected as (select * from selected_runs),
runs as (select * from int_evaluated_runs),
chosen as (
    select
        runs.run_id, runs.kind, runs.architecture, runs."order", runs.lam, runs.seed,
        case
            when runs.kind = 'baseline' then 'baseline: ' || runs.architecture
            when runs."order" = 0 then 'no physics'
            when runs."order" = 1 then 'first order, λ ' || runs.lam
            else 'second order, λ ' || runs.lam
        end as label,
    from selected
    join runs using (kind, architecture, size, target, "order", horizon, lam)
    where runs.horizon in (select horizon from best)
        and (
            runs.kind = 'baseline'
            or (runs.architecture, runs.size, runs.target)
            in (select (architecture, size, target) from best)
        )
)
select * from chosen
