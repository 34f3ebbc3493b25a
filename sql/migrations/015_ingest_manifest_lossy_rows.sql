-- table: ingest_manifest
-- Rows whose free text was not UTF-8, per file (none recorded before).
alter table ingest_manifest add column if not exists lossy_rows bigint default 0
