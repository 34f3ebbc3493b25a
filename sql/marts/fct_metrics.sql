-- grain: one row per run × case (case1: every test window; case2: the begin, middle and end
-- window of each test segment): ADE/FDE in metres as mean and std over windows, MAE/MSE of lat
-- and lon in degrees. params: none
with
errors as (select * from int_prediction_errors),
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
