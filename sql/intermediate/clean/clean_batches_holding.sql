-- grain: the first month of the batch that holds a month (null between batches). params: $m
-- materialized: query
select max(first_month) as first_month
from clean_batches
where first_month <= $m and last_month >= $m
