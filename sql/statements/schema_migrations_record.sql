-- grain: one migration this warehouse now has (applied, or created with). params: $m, $t
-- materialized: statement
insert into schema_migrations values ($m, $t)
