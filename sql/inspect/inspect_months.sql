-- grain: one row per ingested month: its files, positions and last ingest. params: none
-- materialized: query
with
files as (
    select unnest(months) as month, count(*) as files, max(ingested_at) as last_ingested
    from ingest_manifest
    group by 1
),
positions as (select month, count(*) as positions from stg_positions group by 1)
select month, files, coalesce(positions, 0) as positions, last_ingested
from files left join positions using (month)
order by month
