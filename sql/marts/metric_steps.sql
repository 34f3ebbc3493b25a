-- grain: one row per run × case × horizon step: the mean displacement error in metres.
-- params: none
with
predictions as (select * from predictions),
windows as (select window_id, case2_position from fct_windows),
errors as (
    select
        p.run_id,
        p.step,
        w.case2_position,
        2 * 6371000 * asin(sqrt(least(1,
            pow(sin(radians(p.lat_true - p.lat) / 2), 2)
            + cos(radians(p.lat)) * cos(radians(p.lat_true))
            * pow(sin(radians(p.lon_true - p.lon) / 2), 2)
        ))) as error_m,
    from predictions as p
    join windows as w using (window_id)
),
cases as (select * from (values ('case1'), ('case2')) as c(case_name)),
steps as (
    select run_id, cases.case_name as "case", step, avg(error_m) as error_m, count(*) as windows,
    from errors cross join cases
    where cases.case_name = 'case1' or errors.case2_position is not null
    group by all
)
select * from steps
