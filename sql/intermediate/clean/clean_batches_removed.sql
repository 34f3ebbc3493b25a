-- grain: the rows each rule removed, summed over the batches kept. params: none
-- materialized: query
select reason, sum(rows_removed) as rows_removed
from clean_batches
group by reason
order by reason
