"""The comparison report: gather every table and chart from the warehouse into one HTML file."""

import subprocess
import time
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

import duckdb
import jinja2
import pyarrow as pa
import pyarrow.csv as pacsv

from tasks import warehouse
from tasks.config import ReportConfig
from tasks.dataset.facts import current_facts, minutes_text, step_of
from tasks.dataset.version import current_version
from tasks.evaluate.comparison_mart import build_comparisons
from tasks.evaluate.comparisons import LOW_POWER_VESSELS
from tasks.lazy_task import task
from tasks.paths import DataDir
from tasks.repo import REPO_ROOT
from tasks.report.builds import check_build_dir, record_build, write_report
from tasks.report.charts import gather_charts, skill
from tasks.report.failures import failed_runs
from tasks.report.figures import plotly_js
from tasks.report.headline import headline_card, physics_matrix, short_warning
from tasks.report.tables import gather_data, gather_tables, order_name, rows
from tasks.report.verdict import (
    interval,
    period_tested,
    physics_sentence,
    physics_verdicts,
    verdicts,
    warnings,
)

TEMPLATES = REPO_ROOT / "reports" / "templates"
REPORT_TABLES = (
    "report_window_errors",
    "report_epoch_seconds",
    "report_lambda_sweep",
    "report_step_errors",
    "report_tracks",
)
CSV_QUERIES = {"results.csv": "report_results_csv", "comparisons.csv": "report_comparisons_csv"}


def _git_commit() -> str:
    try:
        out = subprocess.run(
            ["git", "rev-parse", "--short", "HEAD"],
            cwd=REPO_ROOT,
            capture_output=True,
            text=True,
            timeout=5,
        )
        return out.stdout.strip() or "unknown"
    except (OSError, subprocess.TimeoutExpired):
        return "unknown"


def render_report(
    con: duckdb.DuckDBPyConnection,
    data: DataDir,
    config_text: str,
    settings: ReportConfig,
    started: float,
    card: dict[str, Any] | None,
) -> str:
    """The report's HTML, self-contained (CSS, Plotly's JavaScript, charts), opening with `card`."""
    version = current_version(con)
    facts = current_facts(data.root, version)
    step_s = step_of(facts)
    if not warehouse.has_relation(con, "fct_comparisons"):  # evaluated by an older version
        build_comparisons(con)
    for stem in REPORT_TABLES:
        warehouse.build(con, stem, {"track_windows": settings.track_windows})
    first_screen, skill_chart = _first_screen(con, card)
    prepared = data.prepared(version) if version else None
    context = first_screen | {
        "verdicts": verdicts(con, step_s),
        "period_tested": period_tested(con, facts),
        "minutes": lambda steps: minutes_text(steps, step_s),
        "physics": physics_verdicts(con),
        "warnings": warnings(con, LOW_POWER_VESSELS),
        "interval": interval,
        "tables": gather_tables(con),
        "data": gather_data(con),
        "charts": gather_charts(con, prepared, step_s, settings, skill_chart),
        "runs": rows(con, "report_run_counts", {"v": version}),
        "config_text": config_text,
        "data_version": version,
        "commit": _git_commit(),
        "generated": datetime.now(UTC).strftime("%Y-%m-%d %H:%M UTC"),
        "css": (TEMPLATES / "report.css").read_text(),
    }
    context["duration_s"] = time.perf_counter() - started
    env = jinja2.Environment(
        loader=jinja2.FileSystemLoader(TEMPLATES), autoescape=True, undefined=jinja2.StrictUndefined
    )
    return env.get_template("report.html.j2").render(**context)


def _first_screen(
    con: duckdb.DuckDBPyConnection, card: dict[str, Any] | None
) -> tuple[dict, str | None]:
    """The failed runs, the headline card, the physics matrix and the skill chart (its div,
    or None)."""
    skill_chart = skill(card["results"], card["minutes"]) if card else None
    context = {
        "card": card,
        "failed_runs": failed_runs(con, current_version(con)),
        "physics_matrix": physics_matrix(con),
        "short_warning": short_warning,
        "plotly_js": plotly_js(),
    }
    return context, skill_chart


def csv_files(con: duckdb.DuckDBPyConnection) -> dict[str, bytes]:
    """The two headline tables as CSV, for pasting numbers elsewhere."""
    files = {}
    for name, stem in CSV_QUERIES.items():
        sink = pa.BufferOutputStream()
        pacsv.write_csv(warehouse.run_query(con, stem, {}), sink)
        files[name] = sink.getvalue().to_pybytes()
    return files


@task(task_run_name="report")
def report_task(data_dir: Path, settings: ReportConfig, config_text: str, build_dir: Path) -> str:
    """Render, write and record the report; publish the verdict as Prefect artifacts."""
    started = time.perf_counter()
    check_build_dir(Path(build_dir), Path(data_dir))
    with warehouse.connect(Path(data_dir)) as con:
        if not warehouse.has_relation(con, "fct_results"):
            raise warehouse.StageError(
                f"{data_dir}: nothing to report yet (no evaluated runs): run `vessel-pinn train`"
            )
        facts = current_facts(Path(data_dir), current_version(con))
        step_s = step_of(facts)
        card = headline_card(con, step_s)
        html = render_report(con, DataDir(data_dir), config_text, settings, started, card)
        headline = warehouse.run_query(con, "report_headline", {"rows": settings.headline_rows})
        headline = headline.to_pylist()
        sentences = [period_tested(con, facts) or ""]
        sentences += [v["sentence"] for v in verdicts(con, step_s)]
        sentences += [physics_sentence(e) for e in physics_verdicts(con)]
        sentences += [f"⚠ {w}" for w in warnings(con, LOW_POWER_VESSELS)]
        path = write_report(html, Path(build_dir), csv_files(con))
        record_build(con, path)
    _artifact(headline, card, sentences, path)
    return str(path)


def _card_markdown(card: dict | None) -> str:
    if card is None:
        return "**No model results yet**: train the grid first."
    r, low_high = card["row"], card["skill_interval"]
    text = (
        f"**{card['model']}**, {card['minutes']} min ahead: skill **{r['skill_pct']:+.1f} %** "
        f"against {card['baseline']} (ADE {r['ade_m']:,.0f} m vs {r['best_baseline_ade_m']:,.0f} m)"
    )
    if low_high:
        text += (
            f"; 95 % interval over {card['comparison']['vessels']} vessels "
            f"{low_high[0]:+.1f} to {low_high[1]:+.1f} %, {card['comparison']['verdict']}"
        )
    return text + "."


def _artifact(headline: list[dict], card: dict | None, sentences: list[str], path: Path) -> None:
    """Publish the verdict to the Prefect UI: a markdown artifact (the headline card, every
    sentence, the headline table) and a table artifact of the headline rows."""
    from prefect.artifacts import create_markdown_artifact, create_table_artifact

    lines = [
        "| model | target | order | λ | ADE (m) | FDE (m) | skill | ADE change |",
        "|---|---|---|---|---:|---:|---:|---:|",
    ]
    table = []
    for r in headline:
        change = "" if r["ade_reduction_pct"] is None else f"{r['ade_reduction_pct']:+.1f} %"
        skill = "" if r["skill_pct"] is None else f"{r['skill_pct']:+.1f} %"
        order = order_name(r)
        lines.append(
            f"| {r['architecture']} {r['size']} | {r['target']} | {order} | {r['lam']:g} "
            f"| {r['ade_m']:,.0f} | {r['fde_m']:,.0f} | {skill} | {change} |"
        )
        table.append({k: v for k, v in r.items()} | {"order": order})
    create_markdown_artifact(
        key="vessel-pinn-report",
        markdown=f"{_card_markdown(card)}\n\nReport: `{path}`\n\n"
        + "\n\n".join(sentences)
        + "\n\n"
        + "\n".join(lines),
        description="Headline results",
    )
    create_table_artifact(
        key="vessel-pinn-results",
        table=table,
        description="Case 1 test results, lowest ADE first (models and baselines)",
    )
