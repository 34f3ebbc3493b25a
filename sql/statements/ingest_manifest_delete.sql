-- grain: removes the manifest entry of a file being replaced. params: $s
-- materialized: statement
delete from ingest_manifest where sha256 = $s
