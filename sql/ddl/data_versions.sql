-- One row per prepared data version: where it lives, whether it is current, its counts and months.
create table if not exists data_versions (
    data_version varchar primary key,
    prepared_at timestamp not null,
    folder varchar not null,
    is_current boolean not null,
    counts json not null,
    months json
)
