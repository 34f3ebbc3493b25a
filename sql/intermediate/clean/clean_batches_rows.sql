-- grain: the rows into and out of cleaning, summed over the batches kept. params: none
-- materialized: query
select coalesce(sum(rows_in), 0) as rows_in, coalesce(sum(rows_out), 0) as rows_out
from (select distinct first_month, rows_in, rows_out from clean_batches)
