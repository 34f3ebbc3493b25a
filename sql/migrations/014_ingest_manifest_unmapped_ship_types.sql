-- table: ingest_manifest
-- Ship-type texts outside the map, per file (none recorded before).
alter table ingest_manifest add column if not exists unmapped_ship_types json default '{}'
