-- grain: one row per recorded run: the data version it was trained or scored on, and the code
-- version that made it. params: none
-- materialized: query
select run_id, data_version, code_version from runs order by run_id
