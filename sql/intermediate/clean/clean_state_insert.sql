-- grain: the state int_positions_clean now reflects. params: $s, $h, $m, $u
-- materialized: statement
insert into clean_state values ($s, $h, $m, $u)
