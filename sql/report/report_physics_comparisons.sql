-- grain: one row per physics comparison (first vs no physics, second vs no physics, second vs
-- first) at each architecture's chosen size and target, Case 1 ADE: the verdict the report
-- leads with and the forest plot. params: none
-- materialized: query
with
chosen as (select * from report_architectures),
comparisons as (select * from fct_comparisons),
picked as (
    select comparisons.*
    from comparisons join chosen using (architecture, size, target, context, horizon)
    where comparisons."case" = 'case1' and comparisons.metric = 'ade'
        and comparisons.comparison = 'physics'
    order by architecture, control desc, treatment
)
select * from picked
