"""`fct_comparisons`: every paired comparison a report makes, over vessels, Holm-adjusted."""

from dataclasses import asdict
from typing import Any

import duckdb
import polars as pl

from tasks import warehouse
from tasks.evaluate.comparisons import compare, holm, pair_runs, verdict
from tasks.evaluate.labels import order_label

PHYSICS_PAIRS = ((1, 0), (2, 0), (2, 1))  # (treatment order, control order)
# metric → its column per window; each family is Holm-adjusted on its own, so adding the
# region metrics leaves the error verdicts as they were
METRICS = {"ade": "ade_m", "fde": "fde_m", "area_90": "area_90_km2", "nll": "nll"}
FAMILIES = (("ade", "fde"), ("area_90", "nll"))
WINDOW_REGIONS_SQL = """
select run_id, window_id, avg(area_90_km2) as area_90_km2, avg(nll) as nll
from ({scores}) group by run_id, window_id
"""
KEY = ("kind", "architecture", "size", "target", "context", "physics_order", "horizon")
GROUP = ("architecture", "size", "target", "context", "horizon")
SCHEMA = {
    "case": pl.String,
    "metric": pl.String,
    "comparison": pl.String,
    "architecture": pl.String,
    "size": pl.String,
    "target": pl.String,
    "context": pl.String,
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
    """Pairs of selected runs to compare: physics orders against each other, the lanes context
    against none, a seed ensemble against its single-seed models, models to the best baseline."""
    models = {tuple(r[k] for k in KEY): r for r in selected if r["kind"] != "baseline"}
    plan = []
    for key, row in sorted(models.items()):
        kind, architecture, size, target, context, order, horizon = key
        group = {k: row[k] for k in GROUP}
        single = models.get(("model", *key[1:]))
        if kind == "ensemble" and single is not None:
            plan.append(group | {"comparison": "ensemble", "treatment": row, "control": single})
        for treated, control in PHYSICS_PAIRS if kind == "model" else ():
            other = models.get(("model", architecture, size, target, context, control, horizon))
            if order == treated and other is not None:
                plan.append(group | {"comparison": "physics", "treatment": row, "control": other})
        plain = models.get(("model", architecture, size, target, "none", order, horizon))
        if kind == "model" and context != "none" and plain is not None:
            plan.append(group | {"comparison": "context", "treatment": row, "control": plain})
        baseline = best_baselines.get(horizon)
        match = [
            r
            for r in selected
            if r["kind"] == "baseline" and (r["architecture"], r["horizon"]) == (baseline, horizon)
        ]
        if match:
            plan.append(group | {"comparison": "baseline", "treatment": row, "control": match[0]})
    return plan


def _label(run: dict, comparison: str) -> str:
    if run["kind"] == "baseline":
        return run["architecture"]
    order = order_label(run["physics_order"], run["kind"])
    return f"{order}, context {run['context']}" if comparison == "context" else order


def _errors_of(errors: dict[tuple, pl.DataFrame], run: dict, case: str, metric: str):  # noqa: ANN202
    frame = errors.get(tuple(run[k] for k in KEY), pl.DataFrame())
    if frame.is_empty():
        return frame
    if case == "case2":
        frame = frame.filter(pl.col("in_case2"))
    picked = frame.select("seed", "mmsi", "window_id", pl.col(METRICS[metric]).alias("error_m"))
    return picked.drop_nulls("error_m")  # a run from before regions has none


def _paired(treatment: pl.DataFrame, control: pl.DataFrame, kind: str) -> pl.DataFrame:
    """Treatment and control errors paired by seed, vessel and window; a run with no seed of its
    own (a baseline control, an ensemble treatment) meets each seed of the other."""
    if kind == "baseline":  # a baseline has no seed: each treatment seed meets the same errors
        seeds = treatment.select("seed").unique()
        control = control.drop("seed").join(seeds, how="cross")
    elif kind == "ensemble":  # an ensemble against its models: it meets each seed's errors
        seeds = control.select("seed").unique()
        treatment = treatment.drop("seed").join(seeds, how="cross")
    return pair_runs(treatment, control)


def comparison_rows(errors_frame: pl.DataFrame, plan: list[dict]) -> pl.DataFrame:
    """One row per planned comparison × case × metric, with Holm over all of them and a verdict."""
    errors = {
        tuple(key): part for key, part in errors_frame.partition_by(list(KEY), as_dict=True).items()
    }
    metrics = [m for m in METRICS if METRICS[m] in errors_frame.columns]
    rows: list[dict[str, Any]] = []
    for item in plan:
        treatment, control = item["treatment"], item["control"]
        for case in ("case1", "case2"):
            for metric in metrics:
                t = _errors_of(errors, treatment, case, metric)
                c = _errors_of(errors, control, case, metric)
                kind = "ensemble" if treatment["kind"] == "ensemble" else control["kind"]
                paired = _paired(t, c, kind) if t.height and c.height else None
                if paired is None or paired.is_empty():
                    continue
                result = asdict(compare(paired))
                rows.append(
                    {k: item[k] for k in ("comparison", *GROUP)}
                    | {"case": case, "metric": metric}
                    | {"treatment": _label(treatment, item["comparison"])}
                    | {"treatment_lam": treatment["lam"]}
                    | {"control": _label(control, item["comparison"])}
                    | {"control_lam": control["lam"]}
                    | result
                    | {"windows": paired.select("window_id").n_unique()}
                )
    for family in FAMILIES:
        members = [r for r in rows if r["metric"] in family]
        for row, p in zip(members, holm([r["p_value"] for r in members]), strict=True):
            row["p_holm"] = p
            row["verdict"] = verdict(row["mean_diff_m"], p)
    return pl.DataFrame(rows, schema=SCHEMA) if rows else pl.DataFrame(schema=SCHEMA)


STRATA = ("manoeuvre", "ship_group")
STRATA_SCHEMA = {
    k: SCHEMA[k] for k in ("architecture", "size", "target", "context", "horizon", "treatment")
} | {"physics_order": pl.Int32, "control": pl.String, "dimension": pl.String}
STRATA_SCHEMA |= {"stratum": pl.String} | {
    k: SCHEMA[k]
    for k in ("mean_diff_m", "ci_low_m", "ci_high_m", "p_value", "vessels", "windows", "low_power")
}


def strata_rows(errors_frame: pl.DataFrame, plan: list[dict]) -> pl.DataFrame:
    """Each model against the best baseline within each manoeuvre and ship-type group (Case 1
    ADE, vessels as the unit): where a model wins, with an interval."""
    errors = {
        tuple(key): part for key, part in errors_frame.partition_by(list(KEY), as_dict=True).items()
    }
    rows: list[dict[str, Any]] = []
    chart = (i for i in plan if i["comparison"] == "baseline" and i["treatment"]["kind"] == "model")
    for item in chart:
        treatment, control = item["treatment"], item["control"]
        t, c = (errors.get(tuple(run[k] for k in KEY)) for run in (treatment, control))
        if t is None or c is None:
            continue
        for dimension in STRATA:
            for (stratum,), part in t.partition_by(dimension, as_dict=True).items():
                pick = ("seed", "mmsi", "window_id", pl.col("ade_m").alias("error_m"))
                other = c.filter(pl.col(dimension) == stratum).select(*pick)
                paired = _paired(part.select(*pick), other, "baseline")
                if paired.is_empty():
                    continue
                result = asdict(compare(paired))
                rows.append(
                    {k: item[k] for k in GROUP}
                    | {
                        "treatment": _label(treatment, "baseline"),
                        "control": control["architecture"],
                    }
                    | {"physics_order": treatment["physics_order"], "dimension": dimension}
                    | {"stratum": stratum, "windows": paired.select("window_id").n_unique()}
                    | {k: result[k] for k in STRATA_SCHEMA if k in result}
                )
    return pl.DataFrame(rows, schema=STRATA_SCHEMA) if rows else pl.DataFrame(schema=STRATA_SCHEMA)


def _store(con: duckdb.DuckDBPyConnection, table: str, frame: pl.DataFrame) -> None:
    warehouse.drop(con, table)
    con.from_arrow(frame.to_arrow()).create(table)


def build_comparisons(con: duckdb.DuckDBPyConnection) -> int:
    """Create or replace `fct_comparisons` and `fct_strata_comparisons` from the selected runs'
    window errors; the comparisons' rows."""
    selected = warehouse.run_query(con, "evaluate_selected_runs", {}).to_pylist()
    best = dict(warehouse.fetch(con, "evaluate_best_baselines"))
    errors = pl.from_arrow(warehouse.run_query(con, "int_comparison_errors", {}))
    if warehouse.has_relation(con, "fct_calibration"):  # the runs have regions: score them too
        scores = WINDOW_REGIONS_SQL.format(scores=warehouse.compiled_sql("int_region_scores"))
        regions = pl.from_arrow(con.sql(scores).to_arrow_table())
        errors = errors.join(regions, on=["run_id", "window_id"], how="left")
    plan = comparison_plan(selected, best)
    _store(con, "fct_comparisons", comparison_rows(errors, plan))
    _store(con, "fct_strata_comparisons", strata_rows(errors, plan))
    return con.table("fct_comparisons").shape[0]
