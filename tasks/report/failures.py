"""The failed runs of a data version, as the report's first screen and the console name them."""

from typing import Any

import duckdb

from tasks import warehouse
from tasks.progress import one_line


def failed_runs(con: duckdb.DuckDBPyConnection, version: str | None) -> list[dict[str, Any]]:
    """Each failed run of `version`: its id, its error on one line, its `error.log` or None."""
    if version is None or not warehouse.has_relation(con, "runs"):
        return []
    rows = warehouse.run_query(con, "report_failed_runs", {"v": version}).to_pylist()
    return [
        {
            "run_id": r["run_id"],
            "error": one_line(r["error"] or "no error recorded"),
            "error_log": r.get("error_log"),
        }
        for r in rows
    ]


def failure_line(run: dict[str, Any]) -> str:
    """`failed run RUN: ERROR (evidence: PATH)`."""
    where = f" (evidence: {run['error_log']})" if run["error_log"] else ""
    return f"failed run {run['run_id']}: {run['error']}{where}"
