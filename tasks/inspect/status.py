"""What a data directory holds: months ingested, rows per stage, data version, runs, report."""

from collections.abc import Callable
from pathlib import Path

import duckdb

from tasks import warehouse
from tasks.cleaning import sql_stages
from tasks.config import Config
from tasks.dataset.months import partial_months
from tasks.dataset.version import (
    current_version,
    data_version,
    month_versions,
    prepared_months,
    shaping_settings,
)
from tasks.progress import one_line
from tasks.runs.planned import PlannedRun
from tasks.runs.record import finished_on_disk

Plan = Callable[[Config, str], list[PlannedRun]]  # the configured grid of a data version
GRAINS = {"int_tracks": "vessels", "fct_trips": "trips", "fct_segments": "segments"}


def _month_state(month: str, now: dict[str, str], prepared: dict[str, str]) -> str:
    """prepared (its files are those of the current data version), stale, or not prepared."""
    if month not in prepared:
        return "not prepared"
    if prepared[month] != now.get(month):
        return "stale: its files changed since the last prepare"
    return "prepared"


def _months(con: duckdb.DuckDBPyConnection, config: Config) -> list[str]:
    if not warehouse.has_relation(con, "stg_positions"):
        return ["  (nothing ingested yet)"]
    now, prepared = month_versions(con), prepared_months(con) or {}
    fraction = config.split.partial_month_fraction
    partial = partial_months(sql_stages.month_positions(con), fraction)
    lines = []
    for month, files, rows, _ in warehouse.fetch(con, "inspect_months"):
        line = (
            f"  {month}: {files} file(s), {rows:,} positions, {_month_state(month, now, prepared)}"
        )
        if month in partial:
            line += (
                f"; partial: {partial[month]:.1%} of the median month's positions (under "
                f"split.partial_month_fraction {fraction:g}), so a time split does not test on it"
            )
        lines.append(line)
    return lines


def _runs(
    con: duckdb.DuckDBPyConnection, data_dir: Path, planned: list[PlannedRun], version: str
) -> list[str]:
    failed: dict[str, tuple[str, str | None]] = {}
    if warehouse.has_relation(con, "runs"):
        rows = warehouse.run_query(con, "report_failed_runs", {"v": version}).to_pylist()
        failed = {r["run_id"]: (r["error"], r.get("error_log")) for r in rows}
    done = {r.run_id for r in planned if finished_on_disk(data_dir, r)}
    bad = [r.run_id for r in planned if r.run_id in failed and r.run_id not in done]
    missing = len(planned) - len(done) - len(bad)
    counts = f"{len(done)} finished, {len(bad)} failed, {missing} missing"
    lines = [f"  configured grid: {len(planned)} runs — {counts}"]
    for run_id in bad:
        error, log = failed[run_id]
        where = f" (evidence: {log})" if log else ""
        lines.append(f"  failed: {run_id}: {one_line(error, 200)}{where}")
    return lines


def describe_status(
    con: duckdb.DuckDBPyConnection, data_dir: Path, config: Config, build_dir: Path, plan: Plan
) -> str:
    """A readable summary of the data directory against a config and the grid `plan` makes of
    a data version."""
    lines = [
        f"data dir: {Path(data_dir).resolve()}",
        "months ingested:",
        *_months(con, config),
        "rows per stage:",
    ]
    lines += [
        f"  {name:<20} {rows:>12,} {GRAINS.get(name, 'rows')}"
        for name, rows in sql_stages.table_counts(con).items()
    ]
    current = current_version(con)
    wanted = (
        data_version(con, shaping_settings(config))
        if warehouse.has_relation(con, "ingest_manifest")
        else None
    )
    state = "none prepared" if current is None else current
    if current and wanted and wanted != current:
        state += f" (the config and archive now call for {wanted}: run `vessel-pinn prepare`)"
    lines.append(f"data version: {state}")
    if current:
        lines += ["runs:", *_runs(con, Path(data_dir), plan(config, current), current)]
    latest = Path(build_dir) / "latest"
    lines.append(
        f"latest report: {latest.resolve() / 'index.html' if latest.exists() else 'none yet'}"
    )
    return "\n".join(lines)


def status_text(data_dir: Path, config: Config, build_dir: Path, plan: Plan) -> str:
    """`describe_status` of the warehouse in `data_dir` (opened read-only)."""
    with warehouse.connect(data_dir, read_only=True) as con:
        return describe_status(con, data_dir, config, build_dir, plan)
