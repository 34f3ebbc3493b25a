-- grain: one row per traffic cell × course sector of the current data version's training split
-- (int_traffic_cells): points, vessels, mean velocity, speed quantiles and the mean residual
-- over constant velocity per future step; a view over the version's Parquet file.
-- params: $traffic_cells_file (relative to the data dir, as fct_trip_points' file)
-- materialized: view
select * from read_parquet($traffic_cells_file)
