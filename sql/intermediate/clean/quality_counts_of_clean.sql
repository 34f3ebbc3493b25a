-- grain: the cleaning stage's counts as a warehouse from before clean_batches kept them. params: none
-- materialized: query
select reason, rows_removed, rows_in, rows_out
from quality_counts
where stage = 'int_positions_clean'
