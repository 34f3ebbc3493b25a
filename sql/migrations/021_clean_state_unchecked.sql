-- table: clean_state
-- Months int_positions_clean's gate has yet to pass (null: every row, as kept before).
alter table clean_state add column if not exists unchecked varchar[]
