"""Evaluation: great-circle errors, the baselines, and the metric tables."""

import itertools
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import duckdb
import numpy as np
import polars as pl
import pyarrow as pa

from models.geodesy import haversine_m
from tasks import warehouse
from tasks.dataset.baseline_rules import Rule, baseline_rules
from tasks.dataset.window_dataset import WindowDataset
from tasks.evaluate.choice import build_choice
from tasks.evaluate.comparison_mart import build_comparisons
from tasks.lazy_task import task
from tasks.runs.folder import RunFolder
from tasks.runs.forecasts import Forecasts, fit_regions, predictions_frame, validation_vessels
from tasks.runs.planned import PlannedRun, code_version
from tasks.runs.record import finished_on_disk, record_run, refresh_predictions
from tasks.runs.regions import Regions
from tasks.runs.spec import PreparedWindows, RunSpec


def baseline_forecasts(data: WindowDataset, rule: Rule, step_s: float) -> Iterator[Forecasts]:
    """A baseline's forecasts of every window of `data`, in batches (lat/lon degrees)."""
    for start in range(0, len(data), 4096):
        rows = np.arange(start, min(start + 4096, len(data)))
        _, _, state = data.batch(rows)
        state = state.numpy()
        pred = rule(state, data.horizon, step_s)  # (B, H, 2) degrees
        block = np.asarray(data.raw)[
            data.starts[rows, None].astype(np.int64) + data.input_steps + np.arange(data.horizon)
        ]
        yield Forecasts(pred, block[..., :2], state, rows, None)  # truth: raw lat/lon


def mean_ade_m(batches: list[Forecasts]) -> float:
    """The mean over windows of the per-window mean great-circle error (m)."""
    errors = [
        haversine_m(b.pred[..., 0], b.pred[..., 1], b.true[..., 0], b.true[..., 1]) for b in batches
    ]
    return float(np.concatenate([e.mean(axis=1) for e in errors]).mean()) if errors else 0.0


def baseline_predictions(
    validation: WindowDataset, test: WindowDataset, rule: Rule, step_s: float
) -> tuple[pl.DataFrame, Regions, float, pl.DataFrame]:
    """A baseline's test predictions with regions calibrated on validation, those regions, its
    validation ADE (m) and each validation vessel's (what the verdict's model must beat)."""
    val = list(baseline_forecasts(validation, rule, step_s))
    regions = fit_regions(val, step_s)
    frame = predictions_frame(baseline_forecasts(test, rule, step_s), test, regions, step_s)
    return frame, regions, mean_ade_m(val), validation_vessels(val, validation)


def _write_baseline(
    folder: RunFolder,
    scored: tuple[pl.DataFrame, Regions, pl.DataFrame],
    result: dict[str, Any],
) -> None:
    frame, regions, vessels = scored
    with folder.writing() as staged:
        staged.write(frame, regions, vessels)
        staged.write_result({"result": result})


def _score_baseline(
    data_dir: Path, run: PlannedRun, rule: Rule, windows: PreparedWindows
) -> dict[str, Any]:
    """Score one baseline at its horizon and write its run folder; its result."""
    started, folder, horizon = time.perf_counter(), Path(windows.folder), run.spec.horizon
    val = WindowDataset(folder, "validation", horizon, windows.input_steps)
    test = WindowDataset(folder, "test", horizon, windows.input_steps)
    frame, regions, val_ade, vessels = baseline_predictions(val, test, rule, windows.step_s)
    out = RunFolder.of(data_dir, run.run_id)
    result = {
        "seconds": time.perf_counter() - started,
        "epochs": 0,
        "best_epoch": 0,
        "parameters": 0,
        "val_loss": None,
        "val_ade_m": val_ade,
        "folder": str(out.path),
    }
    _write_baseline(out, (frame, regions, vessels), result)
    return result


def score_baselines(
    con: duckdb.DuckDBPyConnection,
    data_dir: Path,
    data_version: str,
    windows: PreparedWindows,
    horizons: list[int],
) -> list[str]:
    """Every baseline on the same test windows as the models (validation ADE too); their ids."""
    ids, code = [], code_version()
    rules = baseline_rules(Path(windows.folder))
    for (name, rule), horizon in itertools.product(rules.items(), horizons):
        run = PlannedRun(
            f"baseline-{name}-h{horizon}-{data_version[:8]}-{code[:6]}",
            RunSpec(name, "none", 0, 0.0, horizon, 0, target="none"),
            kind="baseline",
            code_version=code,
        )
        result = finished_on_disk(data_dir, run)
        if RunFolder.of(data_dir, run.run_id).validation_vessels() is None:
            result = None  # scored before validation vessels were kept: scored again (seconds)
        if result is None:
            result = _score_baseline(data_dir, run, rule, windows)
        record_run(con, run, data_version, result, None)
        ids.append(run.run_id)
    return ids


RENAMED_MARTS = (
    ("table", "metrics"),
    ("table", "metric_steps"),
    ("table", "selected_runs"),
    ("view", "predictions"),
)


def build_metrics(con: duckdb.DuckDBPyConnection, run_ids: list[str] | None = None) -> int:
    """Rebuild the predictions view and every metric table in one transaction; metric rows.

    `run_ids` (the grid's runs and the baselines) replace `evaluated_runs`; without them the
    last evaluated grid is scored again.
    """
    params: dict[str, Any] = {}
    with warehouse.transaction(con):
        if run_ids is not None:
            warehouse.drop(con, "evaluated_runs")
            ids = pa.table({"run_id": pa.array(run_ids, pa.string())})
            con.from_arrow(ids).create("evaluated_runs")
        for kind, name in RENAMED_MARTS:  # from before the fct_/int_/stg_ names
            warehouse.drop(con, name, kind)
        refresh_predictions(con)
        rows = warehouse.build(con, "fct_metrics", params)
        warehouse.build(con, "fct_metric_steps", params)
        warehouse.build(con, "fct_selected_runs", params)
        warehouse.build(con, "fct_best_baselines", params)
        warehouse.build(con, "fct_results", params)
        build_choice(con)
        warehouse.build(con, "fct_strata", params)
        _build_calibration(con)
        build_comparisons(con)
    return rows


def _build_calibration(con: duckdb.DuckDBPyConnection) -> None:
    """`fct_calibration`, where runs have prediction regions (runs from before them have none)."""
    has = warehouse.has_relation(con, "stg_predictions")
    if has and warehouse.fetch(con, "evaluate_predictions_have_regions")[0][0]:
        warehouse.build(con, "fct_calibration", {})
    else:
        warehouse.drop(con, "fct_calibration")


ARTIFACT_ROWS = 1000  # the headline artifact: every Case 1 result of a grid this size
ARTIFACT_DECIMALS = {"ade_m": 1, "fde_m": 1, "skill_pct": 2, "ade_reduction_pct": 2}


def _rounded(row: dict[str, Any]) -> dict[str, Any]:
    """A headline row as the artifact shows it: metres to 0.1, percentages to 0.01."""
    return row | {
        k: None if row[k] is None else round(row[k], d) for k, d in ARTIFACT_DECIMALS.items()
    }


@task(task_run_name="evaluate-{data_version}")
def evaluate_task(
    data_dir: Path,
    data_version: str,
    windows: PreparedWindows,
    horizons: list[int],
    run_ids: list[str],
) -> int:
    """Score the baselines, rebuild the metric tables over the grid's runs; metric rows."""
    from prefect.artifacts import create_table_artifact  # Prefect only when a flow runs this

    with warehouse.connect(Path(data_dir)) as con:
        baselines = score_baselines(con, Path(data_dir), data_version, windows, horizons)
        rows = build_metrics(con, [*run_ids, *baselines])
        headline = warehouse.run_query(con, "report_headline", {"rows": ARTIFACT_ROWS}).to_pylist()
    description = "Case 1 test metrics, λ chosen on validation; skill against the best baseline"
    create_table_artifact(
        [_rounded(row) for row in headline], key="headline-results", description=description
    )
    return rows
