-- grain: one row per archive month: the sorted hashes of the files it came from. params: none
-- materialized: query
with files as (select sha256, unnest(months) as month from ingest_manifest)
select month, list(sha256 order by sha256) as shas
from files
group by month
order by month
