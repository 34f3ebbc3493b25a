-- table: quality_results
-- Which rows a gate checked (null: every row, as all gates did before).
alter table quality_results add column if not exists scope varchar
