"""The comparison report: gather every table and chart from the warehouse into one HTML file."""

import os
import subprocess
import time
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

import duckdb
import jinja2
from prefect import task

from tasks import plots, warehouse
from tasks.versions import current_version

REPO = Path(__file__).resolve().parents[1]
TEMPLATES = REPO / "reports" / "templates"
ORDER_NAMES = {0: "No PINN", 1: "First order", 2: "Second order"}
HEADLINE_SQL = """
select architecture, size, "order", horizon, lam, ade_m, fde_m, ade_reduction_pct
from fct_results where "case" = 'case1' order by ade_m limit 12
"""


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
        con, 'select * from fct_results order by architecture, size, horizon, "order", "case"'
    )
    models = [r for r in results if r["architecture"] not in ("cv", "ctra")]
    for r in results:
        r["order_name"] = ORDER_NAMES[r["order"]]
    case1 = [r for r in models if r["case"] == "case1"]
    return {
        "headline": _bold_best([r for r in case1 if r["order"] in (0, 1)], ["ade_m", "fde_m"]),
        "by_horizon": _bold_best(case1, ["ade_m"]),
        "cases": models,
        "errors": _bold_best(case1, ["mae_lat", "mae_lon", "mse_lat", "mse_lon"]),
        "orders": _bold_best([r for r in case1 if r["order"] in (1, 2)], ["ade_m", "fde_m"]),
        "baselines": _bold_best([r for r in results if r["case"] == "case1"], ["ade_m", "fde_m"]),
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


def gather_charts(con: duckdb.DuckDBPyConnection) -> dict[str, str]:
    """The report's SVG charts."""
    windows = _rows(con, 'select * from report_window_errors order by architecture, "order"')
    by_order: dict[str, list[float]] = {ORDER_NAMES[o]: [] for o in ORDER_NAMES}
    for row in windows:
        baseline = row["architecture"] in ("cv", "ctra")
        label = row["architecture"].upper() if baseline else ORDER_NAMES[row["order"]]
        by_order.setdefault(label, []).append(row["ade_m"])
    epochs = {
        ORDER_NAMES[r["order"]]: r["seconds"]
        for r in _rows(con, "select * from report_epoch_seconds")
    }
    sweep = _rows(con, "select * from report_lambda_sweep")
    lam_series = {
        f"{r['architecture']} {r['size']} o{r['order']} h{r['horizon']}": ([], []) for r in sweep
    }
    for r in sweep:
        key = f"{r['architecture']} {r['size']} o{r['order']} h{r['horizon']}"
        lam_series[key][0].append(r["lam"])
        lam_series[key][1].append(r["val_ade_m"])
    steps: dict[str, tuple[list, list]] = {}
    for r in _rows(con, "select * from report_step_errors"):
        series = steps.setdefault(
            f"{r['architecture']} {ORDER_NAMES.get(r['order'], '')}".strip(), ([], [])
        )
        series[0].append(r["step"] * 2)
        series[1].append(r["error_m"])
    return {
        "box": plots.box_chart(
            "Per-window ADE by physics order (selected runs, Case 1)", by_order, "ADE (m)"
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
            "Error by horizon step (Case 1)", steps, "minutes ahead", "mean error (m)"
        ),
        "tracks": _tracks(con),
    }


def _tracks(con: duckdb.DuckDBPyConnection) -> list[str]:
    rows = _rows(con, "select * from report_tracks order by window_id, series, step")
    charts, by_window = [], {}
    for r in rows:
        by_window.setdefault(r["window_id"], {}).setdefault(r["series"], []).append(
            (r["lat"], r["lon"])
        )
    for window_id, series in list(by_window.items())[:4]:
        charts.append(plots.track_chart(f"Test window {window_id}", series))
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


def render_report(con: duckdb.DuckDBPyConnection, config_text: str, started: float) -> str:
    """The report's HTML, self-contained (inline CSS and SVG)."""
    params = {"data_version": current_version(con)}
    for stem in (
        "report_window_errors",
        "report_epoch_seconds",
        "report_lambda_sweep",
        "report_step_errors",
        "report_tracks",
    ):
        warehouse.build_table(con, stem, params)
    env = jinja2.Environment(
        loader=jinja2.FileSystemLoader(TEMPLATES), autoescape=True, undefined=jinja2.StrictUndefined
    )
    context = {
        "tables": gather_tables(con),
        "data": gather_data(con),
        "charts": gather_charts(con),
        "runs": _rows(
            con,
            "select status, count(*) as n, sum(seconds) as seconds from runs "
            "where data_version = $v group by 1",
            {"v": params["data_version"]},
        ),
        "config_text": config_text,
        "data_version": params["data_version"],
        "commit": _git_commit(),
        "generated": datetime.now(UTC).strftime("%Y-%m-%d %H:%M UTC"),
        "css": (TEMPLATES / "report.css").read_text(),
    }
    context["duration_s"] = time.perf_counter() - started
    return env.get_template("report.html.j2").render(**context)


def write_report(html: str, build_dir: Path) -> Path:
    """`<build>/<timestamp>/index.html`, renamed into place, and `<build>/latest` pointing at it."""
    stamp = datetime.now(UTC).strftime("%Y%m%dT%H%M%S%fZ")
    final = Path(build_dir) / stamp
    staging = Path(build_dir) / f".{stamp}.tmp"
    staging.mkdir(parents=True)
    (staging / "index.html").write_text(html)
    os.replace(staging, final)
    link = Path(build_dir) / "latest"
    tmp_link = Path(build_dir) / f".latest-{os.getpid()}"
    tmp_link.unlink(missing_ok=True)
    tmp_link.symlink_to(stamp)
    os.replace(tmp_link, link)
    return final / "index.html"


@task(task_run_name="report")
def report_task(data_dir: str, config_path: str | None, build_dir: str) -> str:
    """Render and write the report; publish a Prefect markdown artifact with the headline table."""
    started = time.perf_counter()
    con = warehouse.connect(Path(data_dir))
    try:
        config_text = Path(config_path).read_text() if config_path else "(defaults)"
        html = render_report(con, config_text, started)
        headline = _rows(
            con,
            HEADLINE_SQL,
        )
    finally:
        con.close()
    path = write_report(html, Path(build_dir))
    _artifact(headline, path)
    return str(path)


def _artifact(headline: list[dict], path: Path) -> None:
    from prefect.artifacts import create_markdown_artifact

    lines = [
        "| model | order | λ | ADE (m) | FDE (m) | ADE change |",
        "|---|---|---|---:|---:|---:|",
    ]
    for r in headline:
        change = "" if r["ade_reduction_pct"] is None else f"{r['ade_reduction_pct']:+.1f} %"
        lines.append(
            f"| {r['architecture']} {r['size']} | {ORDER_NAMES[r['order']]} | {r['lam']:g} "
            f"| {r['ade_m']:,.0f} | {r['fde_m']:,.0f} | {change} |"
        )
    create_markdown_artifact(
        key="vessel-pinn-report",
        markdown=f"Report: `{path}`\n\n" + "\n".join(lines),
        description="Headline results",
    )
