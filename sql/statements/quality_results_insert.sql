-- grain: one expectation of one gate's run. params: $g, $t, $gs, $rt, $rv, $s, $e, $c, $ok, $obs, $n, $scope
-- materialized: statement
insert into quality_results by name
select $g as gate, $t as checked_at, $gs as gate_success, $rt as rows_total,
    $rv as rows_validated, $s as sampled, $e as expectation, $c as "column", $ok as success,
    $obs as observed, $n as unexpected_count, $scope as scope
