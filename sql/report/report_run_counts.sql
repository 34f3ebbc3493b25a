-- grain: The runs of one data version by status, with their training seconds. params: $v
-- materialized: query
select status, count(*) as n, sum(seconds) as seconds
from runs
where data_version = $v
group by status
