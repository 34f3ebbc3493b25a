-- grain: one removal reason of one stage. params: $stage, $reason, $rows, $rows_in, $rows_out
-- materialized: statement
insert into quality_counts values ($stage, $reason, $rows, $rows_in, $rows_out)
