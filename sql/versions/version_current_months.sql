-- grain: the current data version's months, as JSON text. params: none
-- materialized: query
select months
from data_versions
where is_current
