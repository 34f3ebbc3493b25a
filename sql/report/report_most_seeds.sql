-- grain: The most seeds any model result averages. params: none
-- materialized: query
select max(seeds) as seeds
from fct_results
where kind = 'model'
