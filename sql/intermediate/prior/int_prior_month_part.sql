-- grain: one row per split × vessel fold × traffic cell × course sector × step of one month's
-- training and validation trip points ($points_file, as int_prior_month_points writes them).
-- Step 0 holds the cell's own points: their count, the vessels among them, their velocity and
-- position sums; steps 1..$max_steps the points with that many steps ahead in their segment and
-- the sums of their residual over constant velocity in the course frame (along, across to
-- starboard), as a fraction of the CV distance (speed floored at $min_speed_mps). Cells of
-- $cell_m on the grid true at $ref_lat, sectors of 360 / $sectors degrees, folds mmsi % $folds:
-- what int_prior_running_sums adds up month by month. params: $points_file, $ref_lat, $cell_m,
-- $sectors, $step_s, $max_steps, $min_speed_mps, $earth_radius_m, $folds
-- materialized: query
with
points as (
    select
        p.split,
        p.mmsi,
        p.lat,
        p.lon,
        p.sog_mps,
        p.cog_deg,
        list(p.lat) over ahead as lat_ahead,
        list(p.lon) over ahead as lon_ahead,
    from read_parquet($points_file) as p
    window ahead as (
        partition by p.segment_id order by p.ts rows between 1 following and $max_steps following
    )
),
located as (
    select
        points.*,
        (mmsi % $folds)::integer as fold,
        floor($earth_radius_m * radians(lon) * cos(radians($ref_lat)) / $cell_m)::bigint as cell_x,
        floor($earth_radius_m * sin(radians(lat)) / cos(radians($ref_lat)) / $cell_m)::bigint as cell_y,
        floor(mod(cog_deg + 360.0, 360.0) * $sectors / 360.0)::integer % $sectors as sector,
    from points
),
future as (
    select
        split,
        fold,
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
        split,
        fold,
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
        split,
        fold,
        cell_x,
        cell_y,
        sector,
        step::integer as step,
        count(*) as points,
        null::bigint as vessels,
        null::double as east_sum,
        null::double as north_sum,
        null::double as lat_sum,
        null::double as lon_sum,
        sum((north_m * cos(psi) + east_m * sin(psi)) / scale_m) as along_sum,
        sum((east_m * cos(psi) - north_m * sin(psi)) / scale_m) as across_sum,
    from moves
    group by split, fold, cell_x, cell_y, sector, step
),
cells as (
    select
        split,
        fold,
        cell_x,
        cell_y,
        sector,
        0 as step,
        count(*) as points,
        count(distinct mmsi) as vessels,
        sum(sog_mps * sin(radians(cog_deg))) as east_sum,
        sum(sog_mps * cos(radians(cog_deg))) as north_sum,
        sum(lat) as lat_sum,
        sum(lon) as lon_sum,
        null::double as along_sum,
        null::double as across_sum,
    from located
    group by split, fold, cell_x, cell_y, sector
),
part as (select * from cells union all select * from steps)
select * from part order by split, fold, cell_x, cell_y, sector, step
