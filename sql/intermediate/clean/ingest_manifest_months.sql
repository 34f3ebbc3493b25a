-- grain: one row per ingested file: its hash and the months it holds, by hash. params: none
-- materialized: query
select sha256, months
from ingest_manifest
order by sha256
