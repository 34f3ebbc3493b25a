-- grain: Rows into and out of each stage and what each rule removed. params: none
-- materialized: query
select *
from quality_counts
order by stage, rows_removed desc
