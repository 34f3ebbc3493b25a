-- grain: one row per vessel and month of int_trips: its rows and an order-free digest of them
-- (each row's hash, xor-ed; rows are unique by mmsi, ts). params: none
-- materialized: query
with
trips as (select * from int_trips),
vessel_months as (
    select mmsi, strftime(ts, '%Y-%m') as month, count(*) as rows, bit_xor(hash(trips)) as digest
    from trips
    group by mmsi, month
)
select * from vessel_months
