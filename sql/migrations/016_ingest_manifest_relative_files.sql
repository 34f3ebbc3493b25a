-- table: ingest_manifest
-- Manifests from before relative paths named archive files by absolute path; a moved data dir
-- needs them relative to it.
update ingest_manifest
set files = list_transform(files, lambda f: regexp_extract(f, '(archive/month=[^/]+/[^/]+)$', 1))
where len(list_filter(files, lambda f: f like '/%')) > 0
