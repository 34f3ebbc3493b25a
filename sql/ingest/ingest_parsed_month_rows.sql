-- grain: the rows of one month of a parsed input, sorted by vessel and time (ties keep the input's order, as a stable sort would). params: $parsed, $month
-- materialized: query
select * exclude (file_row_number)
from read_parquet($parsed, file_row_number = true)
where strftime(ts, '%Y-%m') = $month
order by mmsi, ts, file_row_number
