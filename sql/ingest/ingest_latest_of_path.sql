-- grain: the manifest entry last ingested under one input path. params: $p
-- materialized: query
select *
from ingest_manifest
where input_path = $p
order by ingested_at desc
limit 1
