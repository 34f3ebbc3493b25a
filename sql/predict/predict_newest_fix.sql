-- grain: the newest position's time in the new dump, in epoch seconds. params: none
-- materialized: query
select epoch(max(ts)) as newest
from stg_positions
