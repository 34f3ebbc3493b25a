"""Paired comparisons of two runs' errors over vessels: bootstrap interval, signed-rank, Holm."""

from dataclasses import dataclass

import numpy as np
import polars as pl
from scipy import stats

LOW_POWER_VESSELS = 10  # fewer test vessels than this: any interval is flagged as low power
ALPHA = 0.05


@dataclass(frozen=True)
class Comparison:
    """Treatment minus control over the windows both share; negative: the treatment errs less."""

    mean_diff_m: float
    ci_low_m: float
    ci_high_m: float
    p_value: float
    vessels: int
    vessels_improved_pct: float
    seeds: int
    low_power: bool


def pair_runs(treatment: pl.DataFrame, control: pl.DataFrame) -> pl.DataFrame:
    """Seed k of treatment against seed k of control, on the windows both scored.

    Each frame has `seed, mmsi, window_id, error_m`; the result `seed, mmsi, window_id, diff_m`.
    """
    keys = ["seed", "mmsi", "window_id"]
    joined = treatment.select(*keys, "error_m").join(
        control.select(*keys, pl.col("error_m").alias("control_m")), on=keys, how="inner"
    )
    return joined.select(*keys, (pl.col("error_m") - pl.col("control_m")).alias("diff_m"))


def vessel_differences(paired: pl.DataFrame) -> pl.DataFrame:
    """Per vessel: the mean difference over its windows, averaged over seeds, and its windows."""
    ordered = paired.sort("mmsi", "seed", "window_id")  # fixed summation order: same bits
    per_seed = ordered.group_by("mmsi", "seed", maintain_order=True).agg(
        pl.col("diff_m").mean().alias("diff_m"), pl.len().alias("windows")
    )
    return per_seed.group_by("mmsi", maintain_order=True).agg(
        pl.col("diff_m").mean(), pl.col("windows").max()
    )


def bootstrap_interval(
    diffs: np.ndarray, weights: np.ndarray, resamples: int = 2000, seed: int = 0
) -> tuple[float, float]:
    """95 % percentile interval of the window-weighted mean, resampling vessels (seeded)."""
    rng = np.random.default_rng(seed)
    picks = rng.integers(0, len(diffs), size=(resamples, len(diffs)))  # [R, V]
    means = (diffs[picks] * weights[picks]).sum(axis=1) / weights[picks].sum(axis=1)  # [R]
    low, high = np.percentile(means, [2.5, 97.5])
    return float(low), float(high)


def signed_rank_p(diffs: np.ndarray) -> float:
    """Two-sided Wilcoxon signed-rank p over vessels; 1.0 when every difference is zero."""
    if not np.any(diffs != 0):
        return 1.0
    return float(stats.wilcoxon(diffs, zero_method="wilcox", alternative="two-sided").pvalue)


def compare(paired: pl.DataFrame, resamples: int = 2000, seed: int = 0) -> Comparison:
    """The paired comparison of `pair_runs` output, vessels as the unit."""
    vessels = vessel_differences(paired)
    diffs = vessels["diff_m"].to_numpy()
    weights = vessels["windows"].to_numpy().astype(float)
    low, high = bootstrap_interval(diffs, weights, resamples, seed)
    return Comparison(
        mean_diff_m=float((diffs * weights).sum() / weights.sum()),
        ci_low_m=low,
        ci_high_m=high,
        p_value=signed_rank_p(diffs),
        vessels=len(diffs),
        vessels_improved_pct=float(100 * (diffs < 0).mean()),
        seeds=paired["seed"].n_unique(),
        low_power=len(diffs) < LOW_POWER_VESSELS,
    )


def holm(p_values: list[float]) -> list[float]:
    """Holm step-down adjusted p-values, in the order given."""
    order = np.argsort(p_values, kind="stable")
    m, running, adjusted = len(p_values), 0.0, [0.0] * len(p_values)
    for rank, index in enumerate(order):
        running = max(running, min(1.0, (m - rank) * p_values[index]))
        adjusted[index] = running
    return adjusted


def verdict(mean_diff_m: float, p_holm: float) -> str:
    """`better` / `worse` when the Holm-adjusted p is below 0.05, else `no clear difference`."""
    if p_holm >= ALPHA or mean_diff_m == 0:
        return "no clear difference"
    return "better" if mean_diff_m < 0 else "worse"
