"""The comparisons a report makes, planned from selected runs and scored on constructed errors."""

import numpy as np
import polars as pl
import pytest

from tasks.evaluate.comparison_mart import comparison_plan, comparison_rows, strata_rows

pytestmark = pytest.mark.slow  # bootstraps thousands of paired comparisons: tens of seconds

SELECTED = [
    {"kind": "model", "architecture": "lstm", "size": "basic", "target": "offset",
     "context": "none", "physics_order": o, "horizon": 10, "lam": lam}
    for o, lam in ((0, 0.0), (1, 0.1), (2, 0.01))
] + [
    {"kind": "baseline", "architecture": b, "size": "", "target": "", "context": "none",
     "physics_order": 0, "horizon": 10, "lam": 0.0}
    for b in ("cv", "stationary")
]  # fmt: skip
SHIFT_M = {0: 0.0, 1: -10.0, 2: 0.0}  # first order is 10 m better everywhere, second the same


def window_errors(vessels: int = 12, seeds: int = 3) -> pl.DataFrame:
    """Errors of every selected run: models per seed, baselines once (seed 0)."""
    rng = np.random.default_rng(0)
    windows = [
        (200_000_000 + v, v * 100 + w, w % 7 == 0, float(rng.gamma(2.0, 400.0)))
        for v in range(vessels)
        for w in range(int(rng.integers(8, 30)))
    ]
    rows = []
    for run in SELECTED:
        for seed in range(seeds) if run["kind"] == "model" else [0]:
            for mmsi, window_id, in_case2, base in windows:
                error = base + 250.0 * seed + SHIFT_M[run["physics_order"]]
                if run["kind"] == "baseline":
                    error = base + (100.0 if run["architecture"] == "cv" else 900.0)
                names = ("kind", "architecture", "size", "target", "context", "physics_order")
                key = {k: run[k] for k in names}
                rows.append(
                    key
                    | {"horizon": 10, "lam": run["lam"], "seed": seed, "mmsi": mmsi}
                    | {"window_id": window_id, "in_case2": in_case2}
                    | {"manoeuvre": "straight" if window_id % 3 else "turning"}
                    | {"ship_group": "cargo" if mmsi % 2 else "towing"}
                    | {"ade_m": error, "fde_m": 2 * error}
                )
    return pl.DataFrame(rows).with_columns(
        pl.col("physics_order", "horizon", "seed").cast(pl.Int32)
    )


@pytest.fixture(scope="module")
def comparisons() -> pl.DataFrame:
    plan = comparison_plan(SELECTED, {10: "cv"})
    return comparison_rows(window_errors(), plan)


def one(frame: pl.DataFrame, treatment: str, control: str, case="case1", metric="ade") -> dict:
    rows = frame.filter(
        (pl.col("treatment") == treatment)
        & (pl.col("control") == control)
        & (pl.col("case") == case)
        & (pl.col("metric") == metric)
    )
    assert rows.height == 1
    return rows.row(0, named=True)


def test_the_plan_pairs_every_order_and_each_model_with_the_best_baseline():
    plan = comparison_plan(SELECTED, {10: "cv"})
    pairs = sorted((p["treatment"]["physics_order"], p["control"]["architecture"], p["control"]["physics_order"])
                   for p in plan)  # fmt: skip
    assert pairs == [(0, "cv", 0), (1, "cv", 0), (1, "lstm", 0), (2, "cv", 0), (2, "lstm", 0),
                     (2, "lstm", 1)]  # fmt: skip


def test_each_horizon_meets_its_own_best_baseline():
    at = [r | {"horizon": h} for r in SELECTED for h in (5, 10)]  # baselines at each horizon
    plan = comparison_plan(at, {5: "cv", 10: "stationary"})
    against = {
        (p["treatment"]["horizon"], p["control"]["horizon"], p["control"]["architecture"])
        for p in plan
        if p["comparison"] == "baseline"
    }
    assert against == {(5, 5, "cv"), (10, 10, "stationary")}


def test_every_comparison_has_both_cases_and_metrics_and_one_holm_family(comparisons):
    assert comparisons.height == 6 * 2 * 2
    assert (comparisons["p_holm"] >= comparisons["p_value"]).all()
    smallest = comparisons["p_value"].min()
    assert comparisons["p_holm"].min() == pytest.approx(smallest * comparisons.height)


def test_known_differences_get_their_verdicts(comparisons):
    first = one(comparisons, "first order", "no physics")
    assert first["mean_diff_m"] == pytest.approx(-10.0) and first["verdict"] == "better"
    assert first["seeds"] == 3 and first["vessels"] == 12 and first["treatment_lam"] == 0.1
    second = one(comparisons, "second order", "no physics")
    assert (second["mean_diff_m"], second["ci_low_m"], second["ci_high_m"]) == (0.0, 0.0, 0.0)
    assert second["verdict"] == "no clear difference"
    assert one(comparisons, "second order", "first order")["verdict"] == "worse"
    fde = one(comparisons, "first order", "no physics", metric="fde")
    assert fde["mean_diff_m"] == pytest.approx(-20.0)


def test_a_baseline_meets_every_seed_of_the_model(comparisons):
    row = one(comparisons, "no physics", "cv")
    assert row["seeds"] == 3
    assert row["mean_diff_m"] == pytest.approx(250.0 - 100.0)  # mean seed level minus cv's 100 m


def test_case_two_uses_only_its_windows_and_flags_low_power():
    errors = window_errors(vessels=6)
    rows = comparison_rows(errors, comparison_plan(SELECTED, {10: "cv"}))
    case2 = one(rows, "first order", "no physics", case="case2")
    expected = errors.filter(pl.col("in_case2"))["window_id"].n_unique()
    assert case2["windows"] == expected < one(rows, "first order", "no physics")["windows"]
    assert rows["low_power"].all()


def test_each_model_meets_the_best_baseline_within_every_stratum():
    errors = window_errors()
    plan = comparison_plan(SELECTED, {10: "cv"})
    rows = strata_rows(errors, plan)
    assert rows.height == 3 * (2 + 2)  # three models × (two manoeuvres + two ship groups)
    cargo = rows.filter((pl.col("stratum") == "cargo") & (pl.col("physics_order") == 0))
    assert cargo["vessels"].to_list() == [6] and cargo["control"].to_list() == ["cv"]
    expected = errors.filter(pl.col("ship_group") == "cargo", pl.col("architecture") == "lstm")
    windows = expected.filter(pl.col("seed") == 0, pl.col("physics_order") == 0)["window_id"]
    assert cargo["windows"].to_list() == [windows.n_unique()]
    assert set(rows["dimension"]) == {"manoeuvre", "ship_group"}
    groups = rows.filter(pl.col("dimension") == "ship_group")
    manoeuvres = rows.filter(pl.col("dimension") == "manoeuvre")
    assert groups["low_power"].all() and set(groups["vessels"]) == {6}  # below 10: no interval
    assert not manoeuvres["low_power"].any() and set(manoeuvres["vessels"]) == {12}


def test_region_metrics_are_compared_in_their_own_holm_family(comparisons):
    errors = window_errors().with_columns(
        (pl.col("ade_m") / 1000).alias("area_90_km2"),  # regions that shrink with the error
        pl.when(pl.col("physics_order") == 2)
        .then(pl.lit(5.0))
        .otherwise(pl.lit(6.0))
        .alias("nll"),  # second order: 1 nat better, exactly
    )
    both = comparison_rows(errors, comparison_plan(SELECTED, {10: "cv"}))
    errors_only = both.filter(pl.col("metric").is_in(["ade", "fde"]))
    assert errors_only.sort(errors_only.columns).equals(comparisons.sort(comparisons.columns))
    assert set(both["metric"]) == {"ade", "fde", "area_90", "nll"}
    area = one(both, "first order", "no physics", metric="area_90")
    assert area["mean_diff_m"] == pytest.approx(-0.010) and area["verdict"] == "better"
    nll = one(both, "second order", "no physics", metric="nll")
    assert nll["mean_diff_m"] == pytest.approx(-1.0) and nll["verdict"] == "better"


def test_a_seed_ensemble_meets_each_seed_of_its_models_and_the_best_baseline():
    ensemble = SELECTED[0] | {"kind": "ensemble"}
    errors = window_errors()
    own = errors.filter(
        pl.col("kind") == "model", pl.col("physics_order") == 0, pl.col("seed") == 0
    )
    ensemble_errors = own.with_columns(
        pl.lit("ensemble").alias("kind"), pl.col("ade_m") + 220.0, pl.col("fde_m") + 440.0
    )  # 30 m better than the seeds' mean level of 250 m
    plan = comparison_plan([*SELECTED, ensemble], {10: "cv"})
    planned = sorted((p["comparison"], p["control"]["architecture"]) for p in plan
                     if p["treatment"]["kind"] == "ensemble")  # fmt: skip
    assert planned == [("baseline", "cv"), ("ensemble", "lstm")]  # no physics or context pairs
    rows = comparison_rows(pl.concat([errors, ensemble_errors]), plan)
    mean = one(rows, "no physics, seed mean", "no physics")
    assert mean["mean_diff_m"] == pytest.approx(-30.0) and mean["seeds"] == 3
    assert mean["verdict"] == "better" and mean["vessels"] == 12
    assert one(rows, "no physics, seed mean", "cv")["mean_diff_m"] == pytest.approx(220.0 - 100.0)
    assert len(strata_rows(pl.concat([errors, ensemble_errors]), plan)) == 3 * (2 + 2)
