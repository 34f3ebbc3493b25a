-- grain: Every paired ADE comparison. params: none
-- materialized: query
select *
from fct_comparisons
where metric = 'ade'
