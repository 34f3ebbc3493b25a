-- grain: One row per data-quality gate: its checks, those that passed, rows validated. params:
-- none
-- materialized: query
select gate, count(*) as checks, count(*) filter (where success) as passed,
    max(rows_validated) as rows_validated, bool_and(success) as success,
from quality_results
group by gate
order by success, gate
