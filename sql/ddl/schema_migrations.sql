-- The migrations of sql/migrations/ this warehouse has applied, or was created with.
create table if not exists schema_migrations (
    migration varchar primary key,
    applied_at timestamp not null
)
