-- grain: one row, how many of train / validation / test have no windows. params: none
-- materialized: query
with
windows as (select * from fct_windows),
present as (select distinct split from windows),
counted as (select 3 - count(*) as value from present where split in ('train', 'validation', 'test'))
select * from counted
