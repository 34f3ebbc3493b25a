-- grain: the staged trip points of the trips no passed fct_trip_points gate has seen (the
-- others come from cache parts that passed it before). params: $trip_points_file, $trip_ids
-- materialized: query
select *
from read_parquet($trip_points_file)
where segment_id in (select unnest($trip_ids::bigint[]))
