"""The report's charts (Plotly), from the report marts: skill, errors, λ, calibration, strata."""

import math
from pathlib import Path
from typing import Any

import duckdb
import plotly.graph_objects as go

from tasks import warehouse
from tasks.config import ReportConfig
from tasks.dataset.facts import minutes
from tasks.evaluate.labels import ORDER_LABELS
from tasks.report import maps
from tasks.report.figures import colour, figure, to_div
from tasks.report.headline import run_label
from tasks.report.strata import strata
from tasks.report.tables import stored_rows
from tasks.report.verdict import BASELINE_SHORT, physics_verdicts

VERDICT_COLOURS = {"better": "#2ca02c", "worse": "#d62728", "no clear difference": "#5b6478"}
QUANTILES = (0.05, 0.25, 0.5, 0.75, 0.95)


def _best_name(con: duckdb.DuckDBPyConnection) -> str:
    best = warehouse.run_query(con, "report_best", {}).to_pylist()
    return f"{best[0]['architecture']} {best[0]['size']}, {best[0]['target']}" if best else ""


def skill(results: list[dict[str, Any]], horizon_text: str) -> go.Figure | None:
    """Skill against the best baseline of every model at one horizon, sorted, best on top; the
    baselines as reference lines."""
    models = sorted((r for r in results if r["kind"] != "baseline"), key=lambda r: r["skill_pct"])
    if not models:
        return None
    fig = figure(
        f"Skill against the best baseline, {horizon_text} minutes ahead (Case 1, test)",
        "skill (%): 100 · (1 − ADE / best baseline's ADE)",
        "",
        height=120 + 22 * len(models),
    )
    for order in sorted({r["physics_order"] for r in models}):
        shown = [r for r in models if r["physics_order"] == order]
        fig.add_trace(
            go.Bar(
                x=[r["skill_pct"] for r in shown],
                y=[run_label(r) for r in shown],
                orientation="h",
                name=ORDER_LABELS[order],
                marker={"color": colour(order)},
                customdata=[[r["ade_m"], r["fde_m"], r["seeds"]] for r in shown],
                hovertemplate="%{y}<br>skill %{x:+.1f} %<br>ADE %{customdata[0]:,.0f} m, "
                "FDE %{customdata[1]:,.0f} m<br>%{customdata[2]} seed(s)<extra></extra>",
            )
        )
    _baseline_lines(fig, [r for r in results if r["kind"] == "baseline"])
    order = [run_label(r) for r in models]
    fig.update_yaxes(categoryorder="array", categoryarray=order)
    fig.update_layout(barmode="overlay", margin={"l": 250, "t": 40})
    return fig


def _baseline_lines(fig: go.Figure, baselines: list[dict[str, Any]]) -> None:
    """Each baseline's skill as a dotted vertical line, labelled with its ADE."""
    baselines = sorted(baselines, key=lambda r: r["skill_pct"])
    for i, r in enumerate(baselines):  # labels alternate ends, so neighbours do not overlap
        name = BASELINE_SHORT.get(r["architecture"], r["architecture"])
        fig.add_vline(
            x=r["skill_pct"],
            line={"dash": "dot", "color": "#1d2330", "width": 1},
            annotation={"text": f"{name} ({r['ade_m']:,.0f} m)", "textangle": -90},
            annotation_position="top left" if i % 2 else "bottom left",
        )


def _box_order(r: dict[str, Any]) -> tuple:
    return r["architecture"], r["physics_order"]


def box(con: duckdb.DuckDBPyConnection) -> go.Figure | None:
    """Per-window ADE per architecture and physics order (5/25/50/75/95 %), and the baselines."""
    groups: dict[str, dict[str, list[float]]] = {}
    by_box = sorted(stored_rows(con, "report_window_errors"), key=_box_order)
    for r in sorted(by_box, key=lambda r: r["kind"], reverse=True):  # models, then baselines
        group = r["architecture"] if r["kind"] == "model" else "baselines"
        name = r["order_label"] if r["kind"] == "model" else r["architecture"]
        groups.setdefault(group, {}).setdefault(name, []).append(r["ade_m"])
    if not groups:
        return None
    fig = figure(
        "Per-window ADE (Case 1) by architecture and physics order, and the baselines; "
        "whiskers 5–95 %",
        "",
        "ADE (m)",
    )
    series = list(dict.fromkeys(name for inner in groups.values() for name in inner))
    for i, name in enumerate(series):
        present = [(g, sorted(inner[name])) for g, inner in groups.items() if inner.get(name)]
        stats = [[_quantile(v, q) for q in QUANTILES] for _, v in present]
        fig.add_trace(
            go.Box(
                x=[g for g, _ in present],
                lowerfence=[s[0] for s in stats],
                q1=[s[1] for s in stats],
                median=[s[2] for s in stats],
                q3=[s[3] for s in stats],
                upperfence=[s[4] for s in stats],
                mean=[sum(v) / len(v) for _, v in present],
                name=name,
                marker={"color": colour(i)},
                offsetgroup=name,
            )
        )
    fig.update_layout(boxmode="group")
    return fig


def _quantile(ordered: list[float], q: float) -> float:
    pos = (len(ordered) - 1) * q
    lo, hi = math.floor(pos), math.ceil(pos)
    return ordered[lo] + (ordered[hi] - ordered[lo]) * (pos - lo)


def _lines(
    fig: go.Figure, series: dict[str, tuple[list, list]], unit: str, dashed: tuple = ()
) -> go.Figure:
    for i, (name, (xs, ys)) in enumerate(series.items()):
        fig.add_trace(
            go.Scatter(
                x=xs,
                y=ys,
                mode="lines+markers",
                name=name,
                line={"color": colour(i), "dash": "dash" if name in dashed else "solid"},
                hovertemplate=f"{name}<br>%{{x:g}}: %{{y:,.1f}} {unit}<extra></extra>",
            )
        )
    return fig


def lambda_sweep(con: duckdb.DuckDBPyConnection) -> go.Figure | None:
    """Validation ADE against λ, one line per architecture and physics order."""
    series: dict[str, tuple[list, list]] = {}
    for r in stored_rows(con, "report_lambda_sweep"):
        xs, ys = series.setdefault(
            f"{r['architecture']} {ORDER_LABELS[r['physics_order']]}", ([], [])
        )
        xs.append(r["lam"])
        ys.append(r["val_ade_m"])
    if not series:
        return None
    fig = figure(
        "Validation ADE against λ (each architecture's chosen size and target)",
        "λ",
        "validation ADE (m)",
    )
    fig.update_xaxes(type="log")
    return _lines(fig, series, "m")


def steps(con: duckdb.DuckDBPyConnection, name: str, step_s: float) -> go.Figure | None:
    """Mean error by minutes ahead for the best model's physics orders and the baselines."""
    series: dict[str, tuple[list, list]] = {}
    for r in stored_rows(con, "report_step_errors"):
        xs, ys = series.setdefault(r["label"], ([], []))
        xs.append(minutes(r["step"], step_s))
        ys.append(r["error_m"])
    if not series:
        return None
    title = f"Error by horizon step (Case 1): {name} by physics order, and the baselines"
    return _lines(figure(title, "minutes ahead", "mean error (m)"), series, "m")


def calibration(con: duckdb.DuckDBPyConnection, name: str, step_s: float) -> go.Figure | None:
    """Observed coverage of the calibrated 90 % and 50 % regions by minutes ahead, against
    nominal, for the best model's physics orders and the best baseline."""
    if not warehouse.has_relation(con, "fct_calibration"):
        return None  # evaluated before regions existed
    series: dict[str, tuple[list, list]] = {}
    for r in warehouse.run_query(con, "report_calibration", {}).to_pylist():
        for level in (90, 50):
            xs, ys = series.setdefault(f"{r['label']}, {level} %", ([], []))
            xs.append(minutes(r["step"], step_s))
            ys.append(100 * r[f"coverage_{level}"])
    if not series:
        return None
    ahead = sorted({x for xs, _ in series.values() for x in xs})
    nominal = {f"nominal {level} %": (ahead, [float(level)] * len(ahead)) for level in (90, 50)}
    title = f"Calibration (test windows): observed coverage of the {name} and best baseline regions"
    fig = figure(title, "minutes ahead", "positions inside (%)")
    return _lines(fig, series | nominal, "%", dashed=tuple(nominal))


def forest(con: duckdb.DuckDBPyConnection) -> go.Figure | None:
    """Each architecture's physics comparisons: mean difference in ADE and its interval."""
    entries = [
        (f"{e['architecture']}: {c['treatment']} − {c['control']}", c)
        for e in physics_verdicts(con)
        for c in e["comparisons"]
    ]
    if not entries:
        return None
    fig = figure(
        "Physics loss: treatment − control ADE per window (95 % interval over vessels)",
        "ADE difference (m); left of 0: the treatment errs less",
        "",
        height=140 + 24 * len(entries),
    )
    for verdict, hue in VERDICT_COLOURS.items():
        shown = [(label, c) for label, c in entries if c["verdict"] == verdict]
        if not shown:
            continue
        fig.add_trace(
            go.Scatter(
                x=[c["mean_diff_m"] for _, c in shown],
                y=[label + (" †" if c["low_power"] else "") for label, c in shown],
                error_x={
                    "type": "data",
                    "symmetric": False,
                    "array": [c["ci_high_m"] - c["mean_diff_m"] for _, c in shown],
                    "arrayminus": [c["mean_diff_m"] - c["ci_low_m"] for _, c in shown],
                },
                mode="markers",
                marker={"symbol": "square", "size": 9, "color": hue},
                name=verdict,
                hovertemplate="%{y}<br>Δ %{x:+,.0f} m<extra>" + verdict + "</extra>",
            )
        )
    fig.add_vline(x=0, line={"dash": "dash", "color": "#1d2330", "width": 1})
    fig.update_layout(margin={"l": 250})
    return fig


def epochs(con: duckdb.DuckDBPyConnection) -> go.Figure | None:
    """Training seconds per epoch by physics order."""
    found = stored_rows(con, "report_epoch_seconds")
    if not found:
        return None
    fig = figure("Training seconds per epoch by physics order", "", "s / epoch")
    labels = [ORDER_LABELS[r["physics_order"]] for r in found]
    fig.add_trace(
        go.Bar(
            x=labels,
            y=[r["seconds"] for r in found],
            marker={"color": [colour(r["physics_order"]) for r in found]},
            hovertemplate="%{x}: %{y:.2f} s / epoch<extra></extra>",
            showlegend=False,
        )
    )
    return fig


def gather_charts(
    con: duckdb.DuckDBPyConnection,
    prepared: Path | None,
    step_s: float,
    settings: ReportConfig,
    skill_chart: go.Figure | None,
) -> dict[str, Any]:
    """Every chart of the report, each a `<div>` (empty string where there is nothing to draw)."""
    name = _best_name(con)
    figures = {
        "skill": skill_chart,
        "box": box(con),
        "epochs": epochs(con),
        "lambda": lambda_sweep(con),
        "steps": steps(con, name, step_s),
        "calibration": calibration(con, name, step_s),
        "forest": forest(con),
        "map": maps.track_map(con, settings.map_points),
        "prior": maps.prior_map(con, settings.prior_cells),
    }
    charts: dict[str, Any] = {
        key: "" if fig is None else to_div(fig, f"chart-{key}") for key, fig in figures.items()
    }
    charts["strata"] = [to_div(f, f"chart-strata-{i}") for i, f in enumerate(strata(con, name))]
    tracks = maps.tracks(con, prepared, name)
    charts["tracks"] = [to_div(f, f"chart-track-{i}") for i, f in enumerate(tracks)]
    charts["best_model"] = name
    return charts
