-- grain: one row per kept segment: its vessel and ship-type group (cargo 70–79, tanker 80–89,
-- passenger 60–69, fishing 30, towing 31, 32 and tug 52, other), as `tasks.ship_types`
-- groups them for the lanes context. params: none
-- materialized: ephemeral
select
    segment_id,
    mmsi,
    case
        when ship_type between 70 and 79 then 'cargo'
        when ship_type between 80 and 89 then 'tanker'
        when ship_type between 60 and 69 then 'passenger'
        when ship_type = 30 then 'fishing'
        when ship_type in (31, 32, 52) then 'towing'
        else 'other'
    end as ship_group,
from fct_segments
