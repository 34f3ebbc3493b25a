-- grain: The newest report built from this data version and these evaluated runs. params:
-- $data_version, $evaluated
-- materialized: query
select path
from report_builds
where data_version = $data_version and evaluated = $evaluated
order by built_at desc
limit 1
