-- grain: the input path under which a file's bytes were ingested (no row: never). params: $sha
-- materialized: query
select input_path
from ingest_manifest
where sha256 = $sha
