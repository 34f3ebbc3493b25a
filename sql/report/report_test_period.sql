-- grain: The test split's first and last time, its vessels and segments. params: none
-- materialized: query
select min(start_ts) as first_ts, max(end_ts) as last_ts, count(distinct mmsi) as vessels,
    count(*) as segments
from fct_segments
where split = 'test'
