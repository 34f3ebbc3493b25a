-- grain: one row per published data version: whether it is the current one. params: none
-- materialized: query
select data_version, is_current from data_versions order by prepared_at
