-- grain: one row per failed run of a data version (`runs` keeps each run id's latest attempt),
-- with its error and the `error.log` it left, if any: what the report's first screen, the
-- console headline and `status` name. params: $v (the data version)
-- materialized: query
select * from runs where status = 'failed' and data_version = $v order by run_id
