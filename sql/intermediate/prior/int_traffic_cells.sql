-- grain: one row per traffic cell × course sector of the training split's trip points: cells of
-- $cell_m on a Lambert cylindrical equal-area grid true at the points' median latitude (whole
-- degrees), sectors of 360 / $sectors degrees of course from north. Points, vessels, the mean
-- velocity and speed quantiles of every point; for the points with $max_steps steps ahead in
-- their segment, the mean residual over constant velocity at each step 1..$max_steps in the
-- course frame (along, across to starboard), as a fraction of the CV distance (speed floored at
-- $min_speed_mps): what the `lanes` baseline adds to a vessel's own CV track. With
-- $left_out_fold ≥ 0, the vessels whose mmsi % $folds is that fold are left out: the prior a
-- training window of that fold reads as a context input (never its own vessel's track).
-- params: $trip_points_file, $segments_file, $cell_m, $sectors, $step_s, $max_steps,
-- $min_speed_mps, $earth_radius_m (models.geodesy's, which the lookup uses too), $folds,
-- $left_out_fold
-- materialized: query
with
training as (
    select segment_id from read_parquet($segments_file)
    where split = 'train' and ($left_out_fold < 0 or mmsi % $folds <> $left_out_fold)
),
points as (
    select
        p.segment_id,
        p.mmsi,
        p.lat,
        p.lon,
        p.sog_mps,
        p.cog_deg,
        list(p.lat) over ahead as lat_ahead,
        list(p.lon) over ahead as lon_ahead,
    from read_parquet($trip_points_file) as p
    semi join training using (segment_id)
    window ahead as (
        partition by p.segment_id order by p.ts rows between 1 following and $max_steps following
    )
),
reference as (select round(median(lat)) as ref_lat from points),
located as (
    select
        points.*,
        reference.ref_lat,
        floor($earth_radius_m * radians(lon) * cos(radians(ref_lat)) / $cell_m)::bigint as cell_x,
        floor($earth_radius_m * sin(radians(lat)) / cos(radians(ref_lat)) / $cell_m)::bigint as cell_y,
        floor(mod(cog_deg + 360.0, 360.0) * $sectors / 360.0)::integer % $sectors as sector,
    from points cross join reference
),
future as (
    select
        cell_x,
        cell_y,
        sector,
        lat,
        radians(cog_deg) as psi,
        sog_mps,
        unnest(range(1, $max_steps + 1)) as step,
        unnest(lat_ahead) as lat_ahead,
        unnest(lon_ahead) as lon_ahead,
        lon,
    from located
    where len(lat_ahead) = $max_steps
),
moves as (
    select
        cell_x,
        cell_y,
        sector,
        step,
        psi,
        sog_mps * step * $step_s as cv_m,
        greatest(sog_mps, $min_speed_mps) * step * $step_s as scale_m,
        $earth_radius_m * radians(lat_ahead - lat) - cv_m * cos(psi) as north_m,
        $earth_radius_m * cos(radians(lat)) * radians(lon_ahead - lon) - cv_m * sin(psi) as east_m,
    from future
),
steps as (
    select
        cell_x,
        cell_y,
        sector,
        step,
        count(*) as points,
        avg((north_m * cos(psi) + east_m * sin(psi)) / scale_m) as along_ratio,
        avg((east_m * cos(psi) - north_m * sin(psi)) / scale_m) as across_ratio,
    from moves
    group by all
),
curves as (
    select
        cell_x,
        cell_y,
        sector,
        min(points) as curve_points,
        list(along_ratio order by step) as along_ratio,
        list(across_ratio order by step) as across_ratio,
    from steps
    group by all
),
cells as (
    select
        cell_x,
        cell_y,
        sector,
        any_value(ref_lat) as ref_lat,
        count(*) as points,
        count(distinct mmsi) as vessels,
        avg(sog_mps * sin(radians(cog_deg))) as east_mps,
        avg(sog_mps * cos(radians(cog_deg))) as north_mps,
        quantile_cont(sog_mps, 0.1) as sog_p10_mps,
        quantile_cont(sog_mps, 0.5) as sog_p50_mps,
        quantile_cont(sog_mps, 0.9) as sog_p90_mps,
        avg(lat) as lat,
        avg(lon) as lon,
    from located
    group by all
),
prior as (
    select cells.*, coalesce(curves.curve_points, 0) as curve_points, along_ratio, across_ratio
    from cells left join curves using (cell_x, cell_y, sector)
    order by cell_x, cell_y, sector
)
select * from prior
