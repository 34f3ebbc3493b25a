-- Rows into and out of each stage, and the rows each cleaning rule removed.
create table if not exists quality_counts (
    stage varchar not null,
    reason varchar not null,
    rows_removed bigint not null,
    rows_in bigint not null,
    rows_out bigint not null,
    primary key (stage, reason)
)
