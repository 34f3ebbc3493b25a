-- grain: the data version being published, as the current one. params: $v, $t, $f, $c, $m
-- materialized: statement
insert into data_versions by name
select $v as data_version, $t as prepared_at, $f as folder, true as is_current, $c as counts,
    $m as months
