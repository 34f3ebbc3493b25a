-- grain: one row, how far the traffic prior's points are from the training split's trip points:
-- |sum of fct_traffic_cells.points − training trip points| (0: the prior counts every training
-- point and nothing of a validation or test vessel).
-- materialized: query
with
training as (select segment_id from fct_segments where split = 'train'),
expected as (select count(*) as n from fct_trip_points semi join training using (segment_id)),
counted as (select coalesce(sum(points), 0) as n from fct_traffic_cells),
compared as (select abs(counted.n - expected.n) as value from counted cross join expected)
select * from compared
