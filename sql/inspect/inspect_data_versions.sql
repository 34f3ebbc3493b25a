-- grain: one row per prepared data version, oldest first. params: none
-- materialized: query
select data_version
from data_versions
order by prepared_at
