-- grain: Splits with fewer vessels than a paired interval needs. params: $low
-- materialized: query
select split, min(vessels) as vessels
from fct_split_summary
group by split
having min(vessels) < $low
order by vessels
