-- One row: the inputs and settings int_positions_clean reflects, and the months its gate has
-- yet to pass.
create table if not exists clean_state (
    settings varchar not null,
    shas varchar[] not null,
    months varchar[] not null,
    unchecked varchar[]
)
