-- grain: one row per run × case × horizon step: the mean displacement error in metres.
-- params: none
with
errors as (select * from int_prediction_errors),
cases as (select * from (values ('case1'), ('case2')) as c(case_name)),
steps as (
    select run_id, cases.case_name as "case", step, avg(error_m) as error_m, count(*) as windows,
    from errors cross join cases
    where cases.case_name = 'case1' or errors.case2_position is not null
    group by all
)
select * from steps
