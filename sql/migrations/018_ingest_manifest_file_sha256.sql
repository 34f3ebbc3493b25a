-- table: ingest_manifest
-- Each archive file's sha256 as written (null: ingested before 2026-12).
alter table ingest_manifest add column if not exists file_sha256 varchar[]
