-- grain: The ingested files, oldest first. params: none
-- materialized: query
select input_path, source, rows_read, rows_written, months
from ingest_manifest
order by ingested_at
