"""The comparison report: gather every table and chart from the warehouse into one HTML file."""

import subprocess
import time
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

import duckdb
import jinja2
import numpy as np
from prefect import task

from tasks import plots, warehouse
from tasks.config import ReportConfig, load_config
from tasks.geodesy import to_local_m
from tasks.report_builds import record_build, write_report
from tasks.target_stats import TARGET_STATS_FILE, load_target_stats
from tasks.verdict import verdicts
from tasks.versions import current_version

REPO = Path(__file__).resolve().parents[1]
TEMPLATES = REPO / "reports" / "templates"
ORDER_NAMES = {0: "No PINN", 1: "First order", 2: "Second order"}
HEADLINE_SQL = """
select kind, architecture, size, target, "order", horizon, lam, ade_m, fde_m, skill_pct,
    ade_reduction_pct
from fct_results where "case" = 'case1' order by ade_m limit $rows
"""
REPORT_TABLES = (
    "report_window_errors",
    "report_epoch_seconds",
    "report_lambda_sweep",
    "report_step_errors",
    "report_tracks",
)


def _rows(
    con: duckdb.DuckDBPyConnection, sql: str, params: dict | None = None
) -> list[dict[str, Any]]:
    return con.sql(sql, params=params or {}).to_arrow_table().to_pylist()


def _bold_best(rows: list[dict], columns: list[str]) -> list[dict]:
    """Mark, per column, the row holding the lowest value (`best` holds the column names)."""
    for column in columns:
        values = [r[column] for r in rows if r.get(column) is not None]
        for row in rows:
            row.setdefault("best", set())
            if values and row.get(column) == min(values):
                row["best"].add(column)
    return rows


def gather_tables(con: duckdb.DuckDBPyConnection) -> dict[str, Any]:
    """Every table of the report, as lists of rows."""
    results = _rows(
        con,
        "select * from fct_results "
        'order by kind desc, architecture, size, target, horizon, "order", "case"',
    )
    for r in results:
        r["order_name"] = ORDER_NAMES[r["order"]] if r["kind"] == "model" else "baseline"
    models = [r for r in results if r["kind"] == "model"]
    case1 = [r for r in models if r["case"] == "case1"]
    everything = sorted((r for r in results if r["case"] == "case1"), key=lambda r: r["ade_m"])
    return {
        "headline": _bold_best([r for r in case1 if r["order"] in (0, 1)], ["ade_m", "fde_m"]),
        "by_horizon": _bold_best(case1, ["ade_m"]),
        "cases": models,
        "errors": _bold_best(case1, ["mae_lat", "mae_lon", "mse_lat", "mse_lon"]),
        "orders": _bold_best([r for r in case1 if r["order"] in (1, 2)], ["ade_m", "fde_m"]),
        "baselines": _bold_best(everything, ["ade_m", "fde_m"]),
        "reduction": [r for r in case1 if r["order"] > 0],
    }


def gather_data(con: duckdb.DuckDBPyConnection) -> dict[str, Any]:
    """The data summary and data-quality sections."""
    return {
        "manifest": _rows(
            con,
            "select input_path, source, rows_read, rows_written, months "
            "from ingest_manifest order by ingested_at",
        ),
        "counts": _rows(con, "select * from quality_counts order by stage, rows_removed desc"),
        "splits": _rows(con, "select * from fct_split_summary"),
        "gates": _rows(con, "select * from quality_results order by success, gate, expectation"),
    }


def _series(rows: list[dict], key: str) -> dict[str, tuple[list, list]]:
    series: dict[str, tuple[list, list]] = {}
    for r in rows:
        xs, ys = series.setdefault(r["label"], ([], []))
        xs.append(r[key])
        ys.append(r["error_m"] if "error_m" in r else r["ade_m"])
    return series


def gather_charts(con: duckdb.DuckDBPyConnection, prepared: Path | None) -> dict[str, Any]:
    """The report's SVG charts."""
    windows = _rows(con, 'select * from report_window_errors order by kind desc, "order", label')
    boxes: dict[str, list[float]] = {}
    for row in windows:
        boxes.setdefault(row["label"], []).append(row["ade_m"])
    epochs = {
        ORDER_NAMES[r["order"]]: r["seconds"]
        for r in _rows(con, "select * from report_epoch_seconds")
    }
    lam_series: dict[str, tuple[list, list]] = {}
    for r in _rows(con, "select * from report_lambda_sweep"):
        key = f"{r['architecture']} {r['target']} o{r['order']} h{r['horizon']}"
        lam_series.setdefault(key, ([], []))[0].append(r["lam"])
        lam_series[key][1].append(r["val_ade_m"])
    steps = _series(_rows(con, "select * from report_step_errors"), "step")
    steps = {k: ([s * 2 for s in xs], ys) for k, (xs, ys) in steps.items()}
    best = warehouse.run_query(con, "report_best", {}).to_pylist()
    name = f"{best[0]['architecture']} {best[0]['size']}, {best[0]['target']}" if best else ""
    return {
        "best_model": name,
        "box": plots.box_chart(
            f"Per-window ADE (Case 1): {name} by physics order, and the baselines", boxes, "ADE (m)"
        ),
        "epochs": plots.bar_chart(
            "Training seconds per epoch by physics order", epochs, "s / epoch"
        ),
        "lambda": plots.line_chart(
            "Validation ADE against λ",
            dict(list(lam_series.items())[:8]),
            "λ",
            "validation ADE (m)",
            log_x=True,
        ),
        "steps": plots.line_chart(
            f"Error by horizon step (Case 1): {name} and the baselines",
            steps,
            "minutes ahead",
            "mean error (m)",
        ),
        "tracks": _tracks(con, prepared, name),
    }


def _tracks(con: duckdb.DuckDBPyConnection, prepared: Path | None, name: str) -> list[str]:
    """Observed history, true future and predictions, in metres from the last observed point."""
    if prepared is None or not (prepared / TARGET_STATS_FILE).exists():
        return []
    input_steps = load_target_stats(prepared).input_steps
    raw = np.load(prepared / "test_raw.npy", mmap_mode="r")
    by_window: dict[int, dict[str, list]] = {}
    starts: dict[int, int] = {}
    for r in _rows(con, "select * from report_tracks"):
        starts[r["window_id"]] = r["start_idx"]
        by_window.setdefault(r["window_id"], {}).setdefault(r["series"], []).append(
            (r["lat"], r["lon"])
        )
    charts = []
    for window_id, series in by_window.items():
        start = starts[window_id]
        history = np.asarray(raw[start : start + input_steps, :2])
        origin = history[-1]
        tracks = {"observed history": history} | {
            name: np.vstack([origin, points]) for name, points in series.items()
        }
        metres = {}
        for name, points in tracks.items():
            north, east = to_local_m(points[:, 0], points[:, 1], origin[0], origin[1])
            metres[name] = list(zip(east.tolist(), north.tolist(), strict=True))
        charts.append(plots.track_chart(f"Test window {window_id}: {name}", metres))
    return charts


def _git_commit() -> str:
    try:
        out = subprocess.run(
            ["git", "rev-parse", "--short", "HEAD"],
            cwd=REPO,
            capture_output=True,
            text=True,
            timeout=5,
        )
        return out.stdout.strip() or "unknown"
    except (OSError, subprocess.TimeoutExpired):
        return "unknown"


def _prepared_folder(con: duckdb.DuckDBPyConnection, version: str | None) -> Path | None:
    rows = con.execute(
        "select folder from data_versions where data_version = $v", {"v": version}
    ).fetchall()
    return Path(rows[0][0]) if rows else None


def render_report(
    con: duckdb.DuckDBPyConnection, config_text: str, settings: ReportConfig, started: float
) -> str:
    """The report's HTML, self-contained (inline CSS and SVG)."""
    version = current_version(con)
    for stem in REPORT_TABLES:
        warehouse.build_table(con, stem, {"track_windows": settings.track_windows})
    env = jinja2.Environment(
        loader=jinja2.FileSystemLoader(TEMPLATES), autoescape=True, undefined=jinja2.StrictUndefined
    )
    context = {
        "verdicts": verdicts(con),
        "tables": gather_tables(con),
        "data": gather_data(con),
        "charts": gather_charts(con, _prepared_folder(con, version)),
        "runs": _rows(
            con,
            "select status, count(*) as n, sum(seconds) as seconds from runs "
            "where data_version = $v group by 1",
            {"v": version},
        ),
        "config_text": config_text,
        "data_version": version,
        "commit": _git_commit(),
        "generated": datetime.now(UTC).strftime("%Y-%m-%d %H:%M UTC"),
        "css": (TEMPLATES / "report.css").read_text(),
    }
    context["duration_s"] = time.perf_counter() - started
    return env.get_template("report.html.j2").render(**context)


@task(task_run_name="report")
def report_task(data_dir: str, config_path: str | None, build_dir: str) -> str:
    """Render, write and record the report; publish a markdown artifact with the verdict."""
    started = time.perf_counter()
    settings = load_config(config_path).report
    con = warehouse.connect(Path(data_dir))
    try:
        config_text = Path(config_path).read_text() if config_path else "(defaults)"
        html = render_report(con, config_text, settings, started)
        headline = _rows(con, HEADLINE_SQL, {"rows": settings.headline_rows})
        sentences = [v["sentence"] for v in verdicts(con)]
        path = write_report(html, Path(build_dir))
        record_build(con, path)
    finally:
        con.close()
    _artifact(headline, sentences, path)
    return str(path)


def _artifact(headline: list[dict], sentences: list[str], path: Path) -> None:
    from prefect.artifacts import create_markdown_artifact

    lines = [
        "| model | target | order | λ | ADE (m) | FDE (m) | skill | ADE change |",
        "|---|---|---|---|---:|---:|---:|---:|",
    ]
    for r in headline:
        change = "" if r["ade_reduction_pct"] is None else f"{r['ade_reduction_pct']:+.1f} %"
        skill = "" if r["skill_pct"] is None else f"{r['skill_pct']:+.1f} %"
        order = ORDER_NAMES[r["order"]] if r["kind"] == "model" else "baseline"
        lines.append(
            f"| {r['architecture']} {r['size']} | {r['target']} | {order} | {r['lam']:g} "
            f"| {r['ade_m']:,.0f} | {r['fde_m']:,.0f} | {skill} | {change} |"
        )
    create_markdown_artifact(
        key="vessel-pinn-report",
        markdown=f"Report: `{path}`\n\n" + "\n\n".join(sentences) + "\n\n" + "\n".join(lines),
        description="Headline results",
    )
