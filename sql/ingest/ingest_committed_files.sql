-- grain: one row per archive file a manifest entry owns, in a stable order. params: none
-- materialized: query
select unnest(files) as f
from ingest_manifest
order by f
