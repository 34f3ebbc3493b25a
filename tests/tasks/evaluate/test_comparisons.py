"""Paired per-vessel comparisons on constructed errors with known answers."""

import numpy as np
import polars as pl
import pytest
from scipy import stats

from tasks.evaluate.comparisons import compare, holm, pair_runs, verdict, vessel_differences


def errors(vessels: int = 12, seeds: int = 3, seed: int = 0) -> pl.DataFrame:
    """Per-window errors of a control run: vessels with 5–40 windows, a level per seed."""
    rng = np.random.default_rng(seed)
    rows = []
    for mmsi in range(vessels):
        for window in range(int(rng.integers(5, 40))):
            base = float(rng.gamma(2.0, 400.0))
            rows += [
                (s, 200_000_000 + mmsi, mmsi * 1000 + window, base + 300.0 * s)
                for s in range(seeds)
            ]
    return pl.DataFrame(rows, schema=["seed", "mmsi", "window_id", "error_m"], orient="row")


def test_a_treatment_ten_metres_better_everywhere_is_better_by_ten():
    control = errors()
    result = compare(pair_runs(control.with_columns(pl.col("error_m") - 10.0), control))
    assert result.mean_diff_m == pytest.approx(-10.0)
    assert result.ci_low_m <= -10.0 + 1e-9 and result.ci_high_m >= -10.0 - 1e-9
    assert result.vessels == 12 and result.seeds == 3 and result.vessels_improved_pct == 100.0
    assert verdict(result.mean_diff_m, holm([result.p_value])[0]) == "better"


def test_identical_runs_are_no_clear_difference_with_a_zero_width_interval():
    control = errors()
    result = compare(pair_runs(control, control))
    assert (result.mean_diff_m, result.ci_low_m, result.ci_high_m) == (0.0, 0.0, 0.0)
    assert result.p_value == 1.0
    assert verdict(result.mean_diff_m, result.p_value) == "no clear difference"


def test_shuffling_windows_between_vessels_moves_the_interval_not_the_mean():
    control = errors()
    rng = np.random.default_rng(1)
    noise = pl.Series(rng.normal(-20.0, 200.0, control.height))
    treatment = control.with_columns(pl.col("error_m") + noise)
    paired = pair_runs(treatment, control)
    owners = paired.select("window_id", "mmsi").unique().sort("window_id")
    moved = owners.with_columns(pl.Series("mmsi", rng.permutation(owners["mmsi"].to_numpy())))
    shuffled = paired.drop("mmsi").join(moved, on="window_id")  # a window keeps all its seeds
    before, after = compare(paired), compare(shuffled)
    assert after.mean_diff_m == pytest.approx(before.mean_diff_m)
    assert (after.ci_low_m, after.ci_high_m) != (before.ci_low_m, before.ci_high_m)


def test_seeds_are_paired_so_a_shared_seed_level_cancels():
    control = errors(seeds=3)  # each seed adds 300 m to every window of both runs
    paired = pair_runs(control.with_columns(pl.col("error_m") - 10.0), control)
    assert paired["diff_m"].to_list() == pytest.approx([-10.0] * control.height)
    other_seed = control.with_columns(pl.col("seed") + 5)
    assert pair_runs(other_seed, control).height == 0  # seed k only meets seed k


def test_a_vessel_is_the_mean_over_seeds_of_its_mean_over_windows():
    paired = pl.DataFrame(
        {
            "seed": [0, 0, 1, 1, 0],
            "mmsi": [1, 1, 1, 1, 2],
            "window_id": [10, 11, 10, 11, 20],
            "diff_m": [-4.0, -6.0, -2.0, -2.0, 8.0],
        }
    )
    vessels = vessel_differences(paired)
    assert vessels.rows() == [(1, -3.5, 2), (2, 8.0, 1)]


def test_the_p_value_is_scipys_signed_rank_over_vessel_means():
    control = errors(vessels=15)
    rng = np.random.default_rng(2)
    treatment = control.with_columns(
        pl.col("error_m") + pl.Series(rng.normal(-15, 80, control.height))
    )
    paired = pair_runs(treatment, control)
    by_hand = paired.group_by("mmsi", "seed").agg(pl.col("diff_m").mean())
    by_hand = by_hand.group_by("mmsi").agg(pl.col("diff_m").mean()).sort("mmsi")
    expected = stats.wilcoxon(by_hand["diff_m"].to_numpy()).pvalue
    assert compare(paired).p_value == pytest.approx(expected)


def test_holm_adjusts_step_down_and_keeps_the_order():
    assert holm([0.01, 0.04, 0.03, 0.005]) == pytest.approx([0.03, 0.06, 0.06, 0.02])
    assert holm([0.5]) == [0.5]


def test_fewer_than_ten_vessels_is_low_power():
    control = errors(vessels=9)
    assert compare(pair_runs(control, control)).low_power
    control = errors(vessels=10)
    assert not compare(pair_runs(control, control)).low_power


def test_the_bootstrap_is_deterministic_and_its_seed_matters():
    control = errors()
    rng = np.random.default_rng(3)
    paired = pair_runs(
        control.with_columns(pl.col("error_m") + pl.Series(rng.normal(0, 100, control.height))),
        control,
    )
    assert compare(paired) == compare(paired)
    assert compare(paired, seed=1).ci_low_m != compare(paired).ci_low_m
