"""The report's SVG charts, from the report marts and the prepared test arrays."""

from pathlib import Path
from typing import Any

import duckdb
import numpy as np
import polars as pl

from models.geodesy import to_local_m
from tasks import warehouse
from tasks.config import ReportConfig
from tasks.dataset.regions import REGION_COLUMNS, ellipse_axes
from tasks.dataset.target_stats import load_target_stats
from tasks.evaluate.labels import ORDER_LABELS
from tasks.layout import TARGET_STATS_FILE, raw_file
from tasks.report import maps, plots
from tasks.report.tables import rows
from tasks.report.verdict import physics_verdicts

SPLIT_ORDER = ("train", "validation", "test")


def _best_name(con: duckdb.DuckDBPyConnection) -> str:
    best = warehouse.run_query(con, "report_best", {}).to_pylist()
    return f"{best[0]['architecture']} {best[0]['size']}, {best[0]['target']}" if best else ""


def box(con: duckdb.DuckDBPyConnection) -> str:
    """Per-window ADE per architecture and physics order, the baselines as their own boxes."""
    groups: dict[str, dict[str, list[float]]] = {}
    for r in rows(
        con, "select * from report_window_errors order by kind desc, architecture, physics_order"
    ):
        group = r["architecture"] if r["kind"] == "model" else "baselines"
        name = r["order_label"] if r["kind"] == "model" else r["architecture"]
        groups.setdefault(group, {}).setdefault(name, []).append(r["ade_m"])
    title = "Per-window ADE (Case 1) by architecture and physics order, and the baselines"
    return plots.box_chart(title, groups, "ADE (m)")


def lambda_sweep(con: duckdb.DuckDBPyConnection) -> str:
    """Validation ADE against λ, one line per architecture and physics order."""
    series: dict[str, tuple[list, list]] = {}
    for r in rows(con, "select * from report_lambda_sweep"):
        xs, ys = series.setdefault(
            f"{r['architecture']} {ORDER_LABELS[r['physics_order']]}", ([], [])
        )
        xs.append(r["lam"])
        ys.append(r["val_ade_m"])
    title = "Validation ADE against λ (each architecture's chosen size and target)"
    return plots.line_chart(title, series, "λ (log scale)", "validation ADE (m)", True, False)


def steps(con: duckdb.DuckDBPyConnection, name: str, step_s: float) -> str:
    """Mean error by minutes ahead for the best model's physics orders and the baselines."""
    series: dict[str, tuple[list, list]] = {}
    for r in rows(con, "select * from report_step_errors"):
        xs, ys = series.setdefault(r["label"], ([], []))
        xs.append(r["step"] * step_s / 60.0)
        ys.append(r["error_m"])
    title = f"Error by horizon step (Case 1): {name} by physics order, and the baselines"
    return plots.line_chart(title, series, "minutes ahead", "mean error (m)")


def calibration(con: duckdb.DuckDBPyConnection, name: str, step_s: float) -> str:
    """Observed coverage of the calibrated 90 % and 50 % regions by minutes ahead, against
    nominal, for the best model's physics orders and the best baseline."""
    if not warehouse.has_relation(con, "fct_calibration"):
        return ""  # evaluated before regions existed
    series: dict[str, tuple[list, list]] = {}
    for r in warehouse.run_query(con, "report_calibration", {}).to_pylist():
        for level in (90, 50):
            xs, ys = series.setdefault(f"{r['label']}, {level} %", ([], []))
            xs.append(r["step"] * step_s / 60.0)
            ys.append(100 * r[f"coverage_{level}"])
    if not series:
        return ""
    minutes = sorted({x for xs, _ in series.values() for x in xs})
    for level in (90, 50):
        series[f"nominal {level} %"] = (minutes, [float(level)] * len(minutes))
    title = f"Calibration (test windows): observed coverage of the {name} and best baseline regions"
    return plots.line_chart(title, series, "minutes ahead", "positions inside (%)")


def forest(con: duckdb.DuckDBPyConnection) -> str:
    """Each architecture's physics comparisons: mean difference in ADE and its interval."""
    entries = [
        {
            "label": f"{e['architecture']}: {c['treatment']} − {c['control']}"
            + (" †" if c["low_power"] else ""),
            "mean": c["mean_diff_m"],
            "low": c["ci_low_m"],
            "high": c["ci_high_m"],
            "verdict": c["verdict"],
        }
        for e in physics_verdicts(con)
        for c in e["comparisons"]
    ]
    title = "Physics loss: treatment − control ADE per window (95 % interval over vessels)"
    return plots.forest_chart(
        title, entries, "ADE difference (m); left of 0: the treatment errs less"
    )


def track_map(con: duckdb.DuckDBPyConnection, max_points: int) -> str:
    """Every segment's interpolated track, coloured by split."""
    lines: dict[str, dict[int, list[tuple[float, float]]]] = {s: {} for s in SPLIT_ORDER}
    points = warehouse.run_query(con, "report_segment_tracks", {"max_points": max_points})
    for r in points.to_pylist():
        lines.setdefault(r["split"], {}).setdefault(r["segment_id"], []).append(
            (r["lat"], r["lon"])
        )
    tracks = {split: list(by_segment.values()) for split, by_segment in lines.items() if by_segment}
    return maps.map_chart("Every segment's track, coloured by split", tracks)


def tracks(con: duckdb.DuckDBPyConnection, prepared: Path | None, name: str) -> list[str]:
    """Observed history, true future and predictions, in metres from the last observed point."""
    if prepared is None or not (prepared / TARGET_STATS_FILE).exists():
        return []
    input_steps = load_target_stats(prepared).input_steps
    raw = np.load(prepared / raw_file("test"), mmap_mode="r")
    by_window: dict[int, dict[str, list]] = {}
    starts: dict[int, int] = {}
    last_regions: dict[int, dict[str, dict]] = {}
    for r in rows(con, "select * from report_tracks"):
        starts[r["window_id"]] = r["start_idx"]
        by_window.setdefault(r["window_id"], {}).setdefault(r["series"], []).append(
            (r["lat"], r["lon"])
        )
        if r.get("r90") is not None:  # the last step's region is the one drawn
            last_regions.setdefault(r["window_id"], {})[r["series"]] = r
    charts = []
    for window_id, series in by_window.items():
        history = np.asarray(raw[starts[window_id] : starts[window_id] + input_steps, :2])
        origin = history[-1]
        shown = {"observed history": history} | {
            label: np.vstack([origin, points]) for label, points in series.items()
        }
        metres = {}
        for label, points in shown.items():
            north, east = to_local_m(points[:, 0], points[:, 1], origin[0], origin[1])
            metres[label] = list(zip(east.tolist(), north.tolist(), strict=True))
        ellipses = _ellipses(last_regions.get(window_id, {}), origin, list(shown))
        charts.append(maps.track_chart(f"Test window {window_id}: {name}", metres, ellipses))
    return charts


def _ellipses(last: dict[str, dict], origin: np.ndarray, labels: list[str]) -> list[tuple]:
    """The calibrated 90 % ellipse at each series' last step: (series index, east m, north m,
    semi-major m, semi-minor m, bearing°)."""
    out = []
    for label, r in last.items():
        axes = ellipse_axes(pl.DataFrame([{k: r[k] for k in REGION_COLUMNS}])).row(0)
        north, east = to_local_m(np.array(r["lat"]), np.array(r["lon"]), origin[0], origin[1])
        out.append((labels.index(label), float(east), float(north), *axes))
    return out


def prior_map(con: duckdb.DuckDBPyConnection, max_cells: int) -> str:
    """The traffic prior: where the training vessels sailed, and which way."""
    if not warehouse.has_relation(con, "fct_traffic_cells"):
        return ""
    cells = warehouse.run_query(con, "report_traffic_cells", {"max_cells": max_cells}).to_pylist()
    title = "The traffic prior (training vessels only): points per cell and their mean heading"
    return maps.density_map(title, cells)


def strata(con: duckdb.DuckDBPyConnection, name: str) -> dict[str, str]:
    """Skill against the best baseline by manoeuvre and by ship-type group, one chart each."""
    if not all(warehouse.has_relation(con, t) for t in ("fct_strata", "fct_strata_comparisons")):
        return {}  # evaluated before strata existed: `vessel-pinn train` scores them
    groups: dict[str, dict[str, dict[str, float]]] = {}
    whiskers: dict[str, dict[tuple[str, str], tuple[float, float]]] = {}
    for r in warehouse.run_query(con, "report_strata", {}).to_pylist():
        if r["kind"] == "baseline":
            continue  # the best baseline is the zero line; the oracle is the ceiling
        stratum = f"{r['stratum']} ({r['vessels']} v)"
        groups.setdefault(r["dimension"], {}).setdefault(stratum, {})[r["label"]] = r["skill_pct"]
        if r["skill_low_pct"] is not None:
            interval = (r["skill_low_pct"], r["skill_high_pct"])
            whiskers.setdefault(r["dimension"], {})[stratum, r["label"]] = interval
    titles = {"manoeuvre": "by observed manoeuvre", "ship_group": "by ship-type group"}
    return {
        dimension: plots.grouped_bar_chart(
            f"Skill against the best baseline {titles[dimension]} (Case 1; 95 % interval over "
            f"vessels where a stratum has ≥ 10): {name}",
            by_stratum,
            "skill (%)",
            whiskers.get(dimension),
        )
        for dimension, by_stratum in groups.items()
    }


def gather_charts(
    con: duckdb.DuckDBPyConnection, prepared: Path | None, step_s: float, settings: ReportConfig
) -> dict[str, Any]:
    """Every chart of the report."""
    name = _best_name(con)
    epochs = {
        ORDER_LABELS[r["physics_order"]]: r["seconds"]
        for r in rows(con, "select * from report_epoch_seconds")
    }
    return {
        "best_model": name,
        "box": box(con),
        "epochs": plots.bar_chart(
            "Training seconds per epoch by physics order", epochs, "s / epoch"
        ),
        "lambda": lambda_sweep(con),
        "steps": steps(con, name, step_s),
        "calibration": calibration(con, name, step_s),
        "forest": forest(con),
        "map": track_map(con, settings.map_points),
        "prior": prior_map(con, settings.prior_cells),
        "strata": strata(con, name),
        "tracks": tracks(con, prepared, name),
    }
