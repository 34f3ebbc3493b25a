-- One row per expectation of each data-quality gate's last run.
create table if not exists quality_results (
    gate varchar not null,
    checked_at timestamp not null,
    gate_success boolean not null,
    rows_total bigint not null,
    rows_validated bigint not null,
    sampled boolean not null,
    expectation varchar not null,
    "column" varchar,
    success boolean not null,
    observed varchar,
    unexpected_count bigint,
    scope varchar
)
