-- grain: one row per interpolated trip point of the current data version (2-minute grid,
-- kinematic features, segment and split): a view over the version's Parquet file.
-- params: $trip_points_file (relative to the data dir, so a moved data dir still works)
-- materialized: view
select * from read_parquet($trip_points_file)
