-- grain: the rows of the months just cleaned, before they are appended. params: none
-- materialized: query
select count(*) as n
from temp.int_positions_clean
