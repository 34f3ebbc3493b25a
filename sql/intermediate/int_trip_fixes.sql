-- grain: one row per point of int_trips, by trip and time: what interpolation reads. params: none
-- materialized: query
select trip_id, epoch_us(ts) / 1e6 as t_s, lat, lon, sog_kn, cog_deg
from int_trips
order by trip_id, ts
