-- One row per vessel and month of int_trips as it was when the int_trips gate last passed: its
-- rows and an order-free digest of them, so the next gate checks only the vessel-months whose
-- rows changed.
create table if not exists trips_checked (
    mmsi bigint not null,
    month varchar not null,
    rows bigint not null,
    digest ubigint not null,
    primary key (mmsi, month)
)
