-- grain: one row per run × test window × step with a prediction region: the observed position's
-- squared Mahalanobis distance d2 under the predicted Gaussian (course frame, metres; the offset
-- on the local tangent plane at the pair's mean latitude), whether the calibrated 50 % and 90 %
-- regions hold it (d2 ≤ r²), their areas (km²) and the Gaussian's negative log-likelihood
-- (nats; positions in metres, before calibration). params: none
-- materialized: ephemeral
with
predictions as (select * from stg_predictions where r90 is not null),
offsets as (
    select
        run_id,
        window_id,
        step,
        sd_along_m,
        sd_across_m,
        corr,
        r50,
        r90,
        radians(lat_true - lat) * 6371000 as d_north,
        radians(lon_true - lon) * 6371000 * cos(radians((lat + lat_true) / 2)) as d_east,
        radians(course_deg) as psi,
    from predictions
),
standardised as (
    select
        *,
        (d_north * cos(psi) + d_east * sin(psi)) / sd_along_m as z_along,
        (d_east * cos(psi) - d_north * sin(psi)) / sd_across_m as z_across,
    from offsets
),
scored as (
    select
        run_id,
        window_id,
        step,
        (z_along * z_along - 2 * corr * z_along * z_across + z_across * z_across)
            / (1 - corr * corr) as d2,
        pi() * sd_along_m * sd_across_m * sqrt(1 - corr * corr) / 1e6 as unit_area_km2,
        ln(2 * pi()) + ln(sd_along_m) + ln(sd_across_m) + 0.5 * ln(1 - corr * corr) as log_norm,
        r50,
        r90,
    from standardised
)
select
    run_id,
    window_id,
    step,
    d2,
    d2 <= r50 * r50 as in_50,
    d2 <= r90 * r90 as in_90,
    unit_area_km2 * r50 * r50 as area_50_km2,
    unit_area_km2 * r90 * r90 as area_90_km2,
    log_norm + 0.5 * d2 as nll,
from scored
