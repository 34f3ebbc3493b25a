-- grain: each vessel of the new dump with its ship type. params: none
-- materialized: query
select mmsi, ship_type
from int_tracks
