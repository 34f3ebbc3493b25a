-- table: runs
-- What a residual model's zero output forecasts: 'cv', or 'lanes' (the context's lanes forecast).
alter table runs add column if not exists residual_over varchar default 'cv'
