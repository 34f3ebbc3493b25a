-- grain: one row: the architecture and size whose selected physics run has the lowest Case 1
-- test ADE. params: none
-- materialized: ephemeral
with
results as (select * from fct_results where "case" = 'case1' and "order" > 0),
ranked as (select architecture, size, horizon from results order by ade_m limit 1)
select * from ranked
