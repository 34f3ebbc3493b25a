-- grain: as int_prior_month_part: the sums of the months up to one month, those up to the month
-- before ($sums_file) plus that month's part ($part_file), added in that order. params:
-- $sums_file, $part_file
-- materialized: query
with
both_months as (
    select * from read_parquet($sums_file)
    union all
    select * from read_parquet($part_file)
),
added as (
    select
        split,
        fold,
        cell_x,
        cell_y,
        sector,
        step,
        sum(points)::bigint as points,
        sum(vessels)::bigint as vessels,
        sum(east_sum) as east_sum,
        sum(north_sum) as north_sum,
        sum(lat_sum) as lat_sum,
        sum(lon_sum) as lon_sum,
        sum(along_sum) as along_sum,
        sum(across_sum) as across_sum,
    from both_months
    group by split, fold, cell_x, cell_y, sector, step
)
select * from added order by split, fold, cell_x, cell_y, sector, step
