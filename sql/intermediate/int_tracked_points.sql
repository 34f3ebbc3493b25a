-- grain: the fixes int_tracks counts over every vessel. params: none
-- materialized: query
select coalesce(sum(n_points), 0) as n
from int_tracks
