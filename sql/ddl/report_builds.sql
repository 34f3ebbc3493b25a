-- One row per report built: its path, and the data version and evaluated runs it shows.
create table if not exists report_builds (
    path varchar not null,
    data_version varchar,
    evaluated varchar not null,
    built_at timestamp not null
)
