-- grain: one row per vessel of the new dump. params: none
-- materialized: query
select distinct mmsi
from stg_positions
