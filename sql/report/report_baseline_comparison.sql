-- grain: One model's Case 1 ADE comparison with the best baseline. params: $a, $c, $h, $o, $s, $t
-- materialized: query
select *
from fct_comparisons
where "case" = 'case1' and metric = 'ade' and comparison = 'baseline' and architecture = $a
    and size = $s and target = $t and context = $c and horizon = $h and treatment = $o
