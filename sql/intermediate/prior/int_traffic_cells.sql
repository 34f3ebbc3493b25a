-- grain: one row per traffic cell × course sector of the training split's trip points: cells of
-- [prior] cell_m on a Lambert cylindrical equal-area grid true at $ref_lat (int_prior_reference),
-- sectors of 360 / [prior] sectors degrees of course from north. Points, vessel-months (each
-- month's distinct vessels, added up), the mean velocity and position of every point; for the
-- points with the longest horizon ahead in their segment, the mean residual over constant
-- velocity at each step in the course frame (along, across to starboard), as a fraction of the
-- CV distance (speed floored at [prior] min_speed_mps): what the `lanes` baseline adds to a
-- vessel's own CV track. Read from the running sums of every month (int_prior_running_sums,
-- $sums_file), training split only. With $left_out_fold ≥ 0, that fold of vessels (mmsi %
-- [prior] folds) is left out: the prior a training window of that fold reads as a context input
-- (never its own vessel's track). params: $sums_file, $ref_lat, $left_out_fold
-- materialized: query
with
training as (
    select * from read_parquet($sums_file)
    where split = 'train' and ($left_out_fold < 0 or fold <> $left_out_fold)
),
steps as (
    select
        cell_x,
        cell_y,
        sector,
        step,
        sum(points) as points,
        sum(along_sum) / sum(points) as along_ratio,
        sum(across_sum) / sum(points) as across_ratio,
    from training
    where step > 0
    group by cell_x, cell_y, sector, step
),
curves as (
    select
        cell_x,
        cell_y,
        sector,
        min(points)::bigint as curve_points,
        list(along_ratio order by step) as along_ratio,
        list(across_ratio order by step) as across_ratio,
    from steps
    group by cell_x, cell_y, sector
),
cells as (
    select
        cell_x,
        cell_y,
        sector,
        $ref_lat::double as ref_lat,
        sum(points)::bigint as points,
        sum(vessels)::bigint as vessel_months,
        sum(east_sum) / sum(points) as east_mps,
        sum(north_sum) / sum(points) as north_mps,
        sum(lat_sum) / sum(points) as lat,
        sum(lon_sum) / sum(points) as lon,
    from training
    where step = 0
    group by cell_x, cell_y, sector
),
prior as (
    select cells.*, coalesce(curves.curve_points, 0) as curve_points, along_ratio, across_ratio
    from cells left join curves using (cell_x, cell_y, sector)
    order by cell_x, cell_y, sector
)
select * from prior
