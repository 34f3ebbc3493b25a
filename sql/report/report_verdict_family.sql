-- grain: The test vessels and the number of error comparisons (the Holm family). params: none
-- materialized: query
select max(vessels) as vessels, count(*) as comparisons
from fct_comparisons
where metric in ('ade', 'fde')
