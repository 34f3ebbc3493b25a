"""Where reports are written, and which report was built from exactly the current results."""

import hashlib
from datetime import UTC, datetime
from pathlib import Path

import duckdb

from tasks import atomic, schema, warehouse
from tasks.dataset.version import current_version
from tasks.lazy_task import task
from tasks.outputs import OutputError
from tasks.repo import digest_code


def check_build_dir(build_dir: Path, data_dir: Path) -> None:
    """Refuse a build dir in the data dir, one that is not a folder, or a `latest` in it that
    is not the link an earlier report made (it would be replaced)."""
    build, data = Path(build_dir).absolute(), Path(data_dir).resolve()
    if build.resolve() == data or data in build.resolve().parents:
        raise OutputError(f"{build}: inside the data dir {data}; write reports elsewhere")
    if build.exists() and not build.is_dir():
        raise OutputError(f"{build}: exists and is not a folder; reports are written into one")
    latest = build / "latest"
    if (latest.exists() or latest.is_symlink()) and not latest.is_symlink():
        raise OutputError(f"{latest}: exists and is not the link an earlier report made")


def write_report(html: str, build_dir: Path, extra: dict[str, bytes] | None = None) -> Path:
    """`<build>/<timestamp>/index.html` (and `extra` files beside it), renamed into place, and
    `<build>/latest` pointing at it."""
    stamp = datetime.now(UTC).strftime("%Y%m%dT%H%M%S%fZ")
    final = Path(build_dir) / stamp
    with atomic.replacing(final, folder=True) as staging:
        (staging / "index.html").write_text(html)
        for name, content in (extra or {}).items():
            (staging / name).write_bytes(content)
    with atomic.replacing(Path(build_dir) / "latest") as link:
        link.symlink_to(stamp)
    return final / "index.html"


REPORT_CODE = (
    "reports/templates",
    "sql/marts",
    "sql/report",
    "tasks.evaluate",
    "tasks.report",
)


def report_code_digest() -> str:
    """Hash of the code that turns evaluated runs into a report: a change there means a new one."""
    return digest_code(*REPORT_CODE)


def _evaluated(con: duckdb.DuckDBPyConnection) -> str:
    """A digest of the evaluated run ids (each names one trained model) and of the report code:
    what a report shows, and how."""
    ids = warehouse.run_query(con, "report_evaluated_run_ids", {})["run_id"].to_pylist()
    rows = [(run_id,) for run_id in ids]  # as fetchall() gave them: earlier digests still match
    return hashlib.sha256((repr(rows) + report_code_digest()).encode()).hexdigest()[:16]


def up_to_date_report(con: duckdb.DuckDBPyConnection) -> str | None:
    """The newest report built from exactly the current data version and evaluated runs."""
    needed = ("report_builds", "evaluated_runs")
    if not all(warehouse.has_relation(con, name) for name in needed):
        return None
    params = {"data_version": current_version(con), "evaluated": _evaluated(con)}
    paths = warehouse.run_query(con, "report_latest_build", params)["path"].to_pylist()
    return paths[0] if paths and Path(paths[0]).exists() else None


def record_build(con: duckdb.DuckDBPyConnection, path: Path) -> None:
    """Note that `path` shows the current data version and evaluated runs."""
    schema.ensure(con, "report_builds")
    built_at = datetime.now(UTC).replace(tzinfo=None)
    row = [str(Path(path).resolve()), current_version(con), _evaluated(con), built_at]
    con.table("report_builds").insert(row)  # path, data_version, evaluated, built_at


@task(task_run_name="up-to-date-report")
def up_to_date_report_task(data_dir: Path) -> str | None:
    """Prefect task over `up_to_date_report`."""
    if not (Path(data_dir) / warehouse.WAREHOUSE_FILE).exists():
        return None
    with warehouse.connect(Path(data_dir), read_only=True) as con:
        return up_to_date_report(con)
