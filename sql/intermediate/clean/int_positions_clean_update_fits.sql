-- grain: the gaps, trips and implied speeds of the fixes the jump rule kept (jump_fits). params: none
-- materialized: statement
update int_positions_clean as c
set gap_s = j.gap_s, trip_seq = j.trip_seq, implied_kn = j.implied_kn
from jump_fits as j
where c.mmsi = j.mmsi and c.ts = j.ts
