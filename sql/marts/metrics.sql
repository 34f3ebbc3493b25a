-- grain: one row per run × case (case1: every test window; case2: the begin, middle and end
-- window of each test segment): ADE/FDE in metres (haversine, R = 6 371 000 m) as mean and
-- std over windows, MAE/MSE of lat and lon in degrees. params: none
with
predictions as (select * from predictions),
windows as (select window_id, case2_position from fct_windows),
errors as (
    select
        p.run_id,
        p.window_id,
        p.step,
        w.case2_position,
        p.lat - p.lat_true as dlat,
        p.lon - p.lon_true as dlon,
        2 * 6371000 * asin(sqrt(least(1,
            pow(sin(radians(p.lat_true - p.lat) / 2), 2)
            + cos(radians(p.lat)) * cos(radians(p.lat_true))
            * pow(sin(radians(p.lon_true - p.lon) / 2), 2)
        ))) as error_m,
    from predictions as p
    join windows as w using (window_id)
),
cases as (select * from (values ('case1'), ('case2')) as c(case_name)),
in_case as (
    select cases.case_name, errors.*
    from errors cross join cases
    where cases.case_name = 'case1' or errors.case2_position is not null
),
per_window as (
    select
        run_id,
        case_name,
        window_id,
        avg(error_m) as ade_m,
        arg_max(error_m, step) as fde_m,
        avg(abs(dlat)) as mae_lat,
        avg(abs(dlon)) as mae_lon,
        avg(dlat * dlat) as mse_lat,
        avg(dlon * dlon) as mse_lon,
    from in_case
    group by all
),
summary as (
    select
        run_id,
        case_name as "case",
        count(*) as windows,
        avg(ade_m) as ade_m,
        stddev_samp(ade_m) as ade_std_m,
        avg(fde_m) as fde_m,
        stddev_samp(fde_m) as fde_std_m,
        avg(mae_lat) as mae_lat,
        avg(mae_lon) as mae_lon,
        avg(mse_lat) as mse_lat,
        avg(mse_lon) as mse_lon,
    from per_window
    group by all
)
select * from summary
