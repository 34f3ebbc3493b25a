-- grain: removes the clean rows from a month on (they are cleaned again); returns their count. params: $start
-- materialized: statement
delete from int_positions_clean where ts >= strptime($start, '%Y-%m')
