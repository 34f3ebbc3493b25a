-- grain: one row per trip point of the current trips: read from the cache's part files, each
-- trip from the part that `trip_index` (registered by tasks/prepare/trip_points/buckets.py) names for it,
-- in segment and time order. params: $parts
-- materialized: query
with
parts as (select * from read_parquet($parts, filename = true, hive_partitioning = false)),
named as (select trip_id, part from trip_index),
current as (
    select parts.* exclude (filename)
    from parts join named
        on parts.segment_id = named.trip_id and parse_filename(parts.filename) = named.part
    order by segment_id, ts
)
select * from current
