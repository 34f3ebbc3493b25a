-- table: ingest_manifest
-- Each archive file's size as written (null: ingested before 2026-12; verify reads its footer).
alter table ingest_manifest add column if not exists file_bytes bigint[]
