-- grain: Every expectation of every gate, failures first. params: none
-- materialized: query
select *
from quality_results
order by success, gate, expectation
