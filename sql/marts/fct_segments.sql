-- grain: one row per kept segment of the current data version: vessel, ship type, split, span.
-- params: $segments_file
-- materialized: table
select * from read_parquet($segments_file)
