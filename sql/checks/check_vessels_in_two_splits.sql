-- grain: one row, the number of vessels whose segments are in more than one of $vessel_splits
-- (all three in a vessel split; a time split lets vessels of the past reappear in test).
-- params: $vessel_splits
-- materialized: query
with
segments as (select * from fct_segments where list_contains($vessel_splits, split)),
vessels as (select mmsi from segments group by mmsi having count(distinct split) > 1),
counted as (select count(*) as value from vessels)
select * from counted
