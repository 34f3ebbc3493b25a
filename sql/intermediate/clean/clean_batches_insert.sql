-- grain: one removal reason of one batch of months. params: $first, $last, $reason, $n, $rows_in, $rows_out
-- materialized: statement
insert into clean_batches values ($first, $last, $reason, $n, $rows_in, $rows_out)
