-- grain: one row per completed run (models and baselines, every data version), as in `runs`:
-- the one place that says which runs count. params: none
-- materialized: view
select * from runs where status = 'completed'
