-- grain: one row per shown test window × series × step: the true future and the predictions
-- of the best model's runs (first seed) and of the best baseline, for the middle windows of
-- the first test segments, with each prediction's region (null for the observed future).
-- params: $track_windows
with
best as (select * from report_best),
best_baseline as (select * from fct_best_baselines where horizon in (select horizon from best)),
chosen as (
    select * from report_chosen_runs
    where kind = 'model' or architecture in (select baseline from best_baseline)
    qualify row_number() over (partition by label order by seed, run_id) = 1
),
shown as (
    select window_id, start_idx from fct_windows
    where split = 'test' and case2_position = 'middle'
        and horizon_steps in (select horizon from best)
    order by segment_id
    limit $track_windows
),
picked as (
    select p.*, chosen.label, chosen.kind, chosen.physics_order,
    from stg_predictions as p
    join chosen using (run_id)
    semi join shown using (window_id)
),
first_run as (select run_id from chosen order by run_id limit 1),
observed as (
    select
        window_id, 'observed future' as series, 0 as rank, step, lat_true as lat, lon_true as lon,
        null::double as sd_along_m, null::double as sd_across_m, null::double as corr,
        null::double as course_deg, null::double as r50, null::double as r90,
    from picked semi join first_run using (run_id)
),
predicted as (
    select
        window_id,
        label as series,
        case when kind = 'baseline' then 1 else 2 + physics_order end as rank,
        step, lat, lon, sd_along_m, sd_across_m, corr, course_deg, r50, r90,
    from picked
),
tracks as (
    select shown.start_idx, t.*
    from (select * from observed union all select * from predicted) as t
    join shown using (window_id)
)
select * from tracks order by window_id, rank, series, step
