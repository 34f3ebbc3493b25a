-- grain: the manifest entry being committed, from the registered one-row frame new_entry. params: none
-- materialized: statement
insert into ingest_manifest by name select * from new_entry
