-- grain: one row, the number of vessels whose segments are in more than one split. params: none
-- materialized: query
with
segments as (select * from fct_segments),
vessels as (select mmsi from segments group by mmsi having count(distinct split) > 1),
counted as (select count(*) as value from vessels)
select * from counted
