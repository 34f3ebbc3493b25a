-- grain: one row per chart series × horizon step (the best model without and with physics,
-- and the baselines), Case 1: mean error in metres over runs of that series. params: none
with
chosen as (select * from report_chosen_runs),
steps as (
    select chosen.kind, chosen.label, chosen.physics_order, s.step, avg(s.error_m) as error_m,
    from fct_metric_steps as s join chosen using (run_id)
    where s."case" = 'case1'
    group by all
    order by chosen.kind desc, chosen.physics_order, chosen.label, s.step
)
select * from steps
