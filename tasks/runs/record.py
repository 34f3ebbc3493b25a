"""The warehouse's record of training runs: `runs`, `run_epochs` and the `stg_predictions` view."""

from dataclasses import asdict
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

import duckdb
import polars as pl
import pyarrow as pa

from tasks import schema, warehouse
from tasks.runs.folder import RunFolder, predictions_relative
from tasks.runs.planned import PlannedRun


def finished_on_disk(data_dir: Path, run: PlannedRun) -> dict[str, Any] | None:
    """The result a run folder holds, if the run completed (folders appear only when complete)."""
    return RunFolder.of(data_dir, run.run_id).result()


def record_run(
    con: duckdb.DuckDBPyConnection,
    run: PlannedRun,
    data_version: str,
    result: dict | None,
    error: str | None,
    error_log: str | None = None,
) -> None:
    """Insert or replace one run's row and its epochs, in one transaction; a failed run's row
    names its `error.log` when it left one."""
    row = asdict(run.spec) | {"run_id": run.run_id, "kind": run.kind, "data_version": data_version}
    row["loss_horizons"] = row["loss_horizons"] and list(row["loss_horizons"])
    row["seeds"] = row["seeds"] and list(row["seeds"])
    row |= {"train_settings": run.train_settings, "code_version": run.code_version}
    row |= {"status": "completed" if error is None else "failed", "error": error}
    row["error_log"] = error_log if error is not None else None
    fields = ("seconds", "epochs", "best_epoch", "parameters", "val_loss", "val_ade_m", "folder")
    row |= {k: (result or {}).get(k) for k in fields}
    row["finished_at"] = datetime.now(UTC).replace(tzinfo=None)
    with warehouse.transaction(con):
        create_run_tables(con)
        warehouse.execute(con, "runs_delete_run", {"id": run.run_id})
        warehouse.execute(con, "run_epochs_delete_run", {"id": run.run_id})
        warehouse.execute(con, "run_validation_vessels_delete_run", {"id": run.run_id})
        con.register("new_run", pa.Table.from_pylist([row]))
        warehouse.execute(con, "runs_insert_new")
        con.unregister("new_run")
        folder = RunFolder(Path(result["folder"])) if result else None
        _insert(con, "run_epochs", run.run_id, folder and folder.history())
        _insert(con, "run_validation_vessels", run.run_id, folder and folder.validation_vessels())


def _insert(
    con: duckdb.DuckDBPyConnection, table: str, run_id: str, frame: pl.DataFrame | None
) -> None:
    """Insert a run's rows of `table` from its folder's frame, if it has one."""
    if frame is None:
        return
    con.register(
        f"new_{table.removeprefix('run_')}", frame.with_columns(pl.lit(run_id).alias("run_id"))
    )
    warehouse.execute(con, f"{table}_insert_new")
    con.unregister(f"new_{table.removeprefix('run_')}")


def create_run_tables(con: duckdb.DuckDBPyConnection) -> None:
    """`runs`, `run_epochs` and `run_validation_vessels`, created or brought up to date."""
    schema.ensure(con, "runs")
    schema.ensure(con, "run_epochs")
    schema.ensure(con, "run_validation_vessels")
    warehouse.build(con, "stg_runs", {})


def latest_runs(con: duckdb.DuckDBPyConnection) -> dict[tuple, dict[str, Any]]:
    """The latest completed model run of each grid point, as a row."""
    if not warehouse.has_relation(con, "stg_runs"):
        return {}
    rows = warehouse.run_query(con, "runs_latest_models", {}).to_pylist()
    return {_spec_key(r | {"context": r.get("context") or "none"}): r for r in rows}


def _spec_key(row: dict[str, Any]) -> tuple:
    """A run's place in the grid; the other spec fields are what `why_train` compares."""
    return tuple(
        row[n]
        for n in (
            "architecture",
            "size",
            "target",
            "context",
            "physics_order",
            "lam",
            "horizon",
            "seed",
        )
    )


def spec_key(run: PlannedRun) -> tuple:
    """The key `latest_runs` uses for a planned run."""
    return _spec_key(asdict(run.spec))


def refresh_predictions(con: duckdb.DuckDBPyConnection) -> None:
    """Point the `stg_predictions` view at the predictions of the grid last evaluated (before
    any evaluation, of every completed run): evaluation reads no older run's predictions, so
    its cost does not grow with the months behind it."""
    create_run_tables(con)
    evaluated = warehouse.has_relation(con, "evaluated_runs")
    rows = warehouse.fetch(con, "runs_evaluated_ids" if evaluated else "runs_completed_ids")
    files = [predictions_relative(run_id) for (run_id,) in rows]
    if not files:
        warehouse.drop(con, "stg_predictions", "view")
        return
    warehouse.build(con, "stg_predictions", {"prediction_files": files})
