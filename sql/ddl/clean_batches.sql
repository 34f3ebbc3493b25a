-- The cleaning counts of each batch of months cleaned together (a row per removal reason).
create table if not exists clean_batches (
    first_month varchar not null,
    last_month varchar not null,
    reason varchar not null,
    rows_removed bigint not null,
    rows_in bigint not null,
    rows_out bigint not null
)
