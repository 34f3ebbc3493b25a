-- grain: one row per traffic cell of the prior (its course sectors summed), the $max_cells
-- busiest: where it is, its points and the mean velocity of its traffic, for the report's map.
-- params: $max_cells
-- materialized: query
with
cells as (
    select
        cell_x,
        cell_y,
        sum(points * lat) / sum(points) as lat,
        sum(points * lon) / sum(points) as lon,
        sum(points) as points,
        sum(points * east_mps) / sum(points) as east_mps,
        sum(points * north_mps) / sum(points) as north_mps,
    from fct_traffic_cells
    group by cell_x, cell_y
),
busiest as (select * from cells order by points desc, cell_x, cell_y limit $max_cells)
select * from busiest
