-- grain: the current data version (no row before the first prepare). params: none
-- materialized: query
select data_version
from data_versions
where is_current
