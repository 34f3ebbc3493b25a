-- grain: removes the fixes the jump rule lost (the registered frame jump_lost). params: none
-- materialized: statement
delete from int_positions_clean as c using jump_lost as j where c.mmsi = j.mmsi and c.ts = j.ts
