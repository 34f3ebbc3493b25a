"""`fct_comparisons`: every paired comparison a report makes, over vessels, Holm-adjusted."""

from dataclasses import asdict
from typing import Any

import duckdb
import polars as pl

from tasks import warehouse
from tasks.evaluate.comparisons import compare, holm, pair_runs, verdict
from tasks.evaluate.labels import ORDER_LABELS

PHYSICS_PAIRS = ((1, 0), (2, 0), (2, 1))  # (treatment order, control order)
KEY = ("kind", "architecture", "size", "target", "physics_order", "horizon")
SCHEMA = {
    "case": pl.String,
    "metric": pl.String,
    "comparison": pl.String,
    "architecture": pl.String,
    "size": pl.String,
    "target": pl.String,
    "horizon": pl.Int32,
    "treatment": pl.String,
    "treatment_lam": pl.Float64,
    "control": pl.String,
    "control_lam": pl.Float64,
    "mean_diff_m": pl.Float64,
    "ci_low_m": pl.Float64,
    "ci_high_m": pl.Float64,
    "p_value": pl.Float64,
    "p_holm": pl.Float64,
    "vessels": pl.Int64,
    "vessels_improved_pct": pl.Float64,
    "seeds": pl.Int64,
    "windows": pl.Int64,
    "low_power": pl.Boolean,
    "verdict": pl.String,
}


def comparison_plan(selected: list[dict], best_baselines: dict[int, str]) -> list[dict]:
    """Pairs of selected runs to compare: physics orders against each other, models to baseline."""
    models = {tuple(r[k] for k in KEY): r for r in selected if r["kind"] == "model"}
    plan = []
    for key, row in sorted(models.items()):
        _, architecture, size, target, order, horizon = key
        group = {"architecture": architecture, "size": size, "target": target, "horizon": horizon}
        for treated, control in PHYSICS_PAIRS:
            other = models.get(("model", architecture, size, target, control, horizon))
            if order == treated and other is not None:
                plan.append(group | {"comparison": "physics", "treatment": row, "control": other})
        baseline = best_baselines.get(horizon)
        match = [r for r in selected if r["kind"] == "baseline" and r["architecture"] == baseline]
        if match:
            plan.append(group | {"comparison": "baseline", "treatment": row, "control": match[0]})
    return plan


def _label(run: dict) -> str:
    return ORDER_LABELS[run["physics_order"]] if run["kind"] == "model" else run["architecture"]


def _errors_of(errors: dict[tuple, pl.DataFrame], run: dict, case: str, metric: str):  # noqa: ANN202
    frame = errors.get(tuple(run[k] for k in KEY), pl.DataFrame())
    if frame.is_empty():
        return frame
    if case == "case2":
        frame = frame.filter(pl.col("in_case2"))
    return frame.select("seed", "mmsi", "window_id", pl.col(f"{metric}_m").alias("error_m"))


def _paired(treatment: pl.DataFrame, control: pl.DataFrame, kind: str) -> pl.DataFrame:
    if kind == "baseline":  # a baseline has no seed: each treatment seed meets the same errors
        seeds = treatment.select("seed").unique()
        control = control.drop("seed").join(seeds, how="cross")
    return pair_runs(treatment, control)


def comparison_rows(errors_frame: pl.DataFrame, plan: list[dict]) -> pl.DataFrame:
    """One row per planned comparison × case × metric, with Holm over all of them and a verdict."""
    errors = {
        tuple(key): part for key, part in errors_frame.partition_by(list(KEY), as_dict=True).items()
    }
    rows: list[dict[str, Any]] = []
    for item in plan:
        treatment, control = item["treatment"], item["control"]
        for case in ("case1", "case2"):
            for metric in ("ade", "fde"):
                t = _errors_of(errors, treatment, case, metric)
                c = _errors_of(errors, control, case, metric)
                paired = _paired(t, c, control["kind"]) if t.height and c.height else None
                if paired is None or paired.is_empty():
                    continue
                result = asdict(compare(paired))
                rows.append(
                    {k: item[k] for k in ("comparison", "architecture", "size", "target")}
                    | {"case": case, "metric": metric, "horizon": item["horizon"]}
                    | {"treatment": _label(treatment), "treatment_lam": treatment["lam"]}
                    | {"control": _label(control), "control_lam": control["lam"]}
                    | result
                    | {"windows": paired.select("window_id").n_unique()}
                )
    adjusted = holm([r["p_value"] for r in rows])
    for row, p in zip(rows, adjusted, strict=True):
        row["p_holm"] = p
        row["verdict"] = verdict(row["mean_diff_m"], p)
    return pl.DataFrame(rows, schema=SCHEMA) if rows else pl.DataFrame(schema=SCHEMA)


def build_comparisons(con: duckdb.DuckDBPyConnection) -> int:
    """Create or replace `fct_comparisons` from the selected runs' window errors; its rows."""
    selected = con.sql("select * from fct_selected_runs").to_arrow_table().to_pylist()
    best = dict(con.execute("select horizon, baseline from fct_best_baselines").fetchall())
    errors = pl.from_arrow(warehouse.run_query(con, "int_comparison_errors", {}))
    con.register("comparison_frame", comparison_rows(errors, comparison_plan(selected, best)))
    try:
        con.execute("create or replace table fct_comparisons as select * from comparison_frame")
    finally:
        con.unregister("comparison_frame")
    return warehouse.scalar(con, "select count(*) from fct_comparisons")
