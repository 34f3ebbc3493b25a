-- grain: one row per physics order: mean training seconds per epoch over the trained runs.
-- params: none
with
runs as (select * from int_evaluated_runs where kind = 'model' and epochs > 0),
epochs as (select * from run_epochs semi join runs using (run_id)),
joined as (select runs.physics_order, epochs.seconds from epochs join runs using (run_id)),
per_order as (select physics_order, avg(seconds) as seconds from joined group by all order by physics_order)
select * from per_order
