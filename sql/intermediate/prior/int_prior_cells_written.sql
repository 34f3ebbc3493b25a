-- grain: the cells of a written traffic prior file. params: $f
-- materialized: query
select count(*) as n
from read_parquet($f)
