-- grain: removes every batch from a month on, before they are cleaned again. params: $m
-- materialized: statement
delete from clean_batches where last_month >= $m
