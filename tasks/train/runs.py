"""The warehouse's record of training runs: `runs`, `run_epochs` and the `stg_predictions` view."""

import json
import shutil
from dataclasses import asdict
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

import duckdb
import polars as pl

from tasks import warehouse
from tasks.config import Config
from tasks.dataset.facts import load_prepared
from tasks.dataset.version import current_version, prepared_dir
from tasks.lazy_task import task
from tasks.paths import RUNS, DataDir
from tasks.progress import one_line
from tasks.train.evidence import evidence_file
from tasks.train.grid import PlannedRun, describe_plan, expand_grid, why_train
from tasks.train.specs import PreparedWindows

RUNS_DDL = """
create table if not exists runs (
    run_id varchar primary key,
    kind varchar not null,
    architecture varchar not null,
    size varchar not null,
    physics_order integer not null,
    lam double not null,
    horizon integer not null,
    seed integer not null,
    earth varchar not null,
    kinematics varchar not null,
    target varchar not null,
    frame varchar not null,
    step_inputs boolean not null,
    position_inputs boolean not null,
    context varchar not null default 'none',
    trained_horizon integer,
    loss_horizons integer[],
    seeds integer[],
    data_version varchar not null,
    status varchar not null,
    error varchar,
    error_log varchar,
    seconds double,
    epochs integer,
    best_epoch integer,
    parameters bigint,
    val_loss double,
    val_ade_m double,
    folder varchar,
    train_settings varchar,
    code_version varchar,
    finished_at timestamp not null
)
"""
# Columns added since the first release, for warehouses that hold runs from before them.
RUNS_MIGRATIONS = (
    "alter table runs add column if not exists kind varchar default 'model'",
    "alter table runs add column if not exists target varchar default 'absolute'",
    "alter table runs add column if not exists frame varchar default 'north_east'",
    "alter table runs add column if not exists step_inputs boolean default false",
    "alter table runs add column if not exists position_inputs boolean default false",
    "alter table runs add column if not exists train_settings varchar",
    "alter table runs add column if not exists code_version varchar",
    "alter table runs add column if not exists trained_horizon integer",
    "alter table runs add column if not exists loss_horizons integer[]",
    "alter table runs add column if not exists context varchar default 'none'",
    "alter table runs add column if not exists seeds integer[]",
    "alter table runs add column if not exists error_log varchar",
)
EPOCHS_DDL = """
create table if not exists run_epochs (
    run_id varchar not null, epoch integer not null, train_data_loss double,
    train_physics_loss double, val_loss double, val_ade_m double, lr double, seconds double,
    primary key (run_id, epoch)
)
"""


def runs_dir(data_dir: Path) -> Path:
    """Where run folders live: `<data-dir>/runs/<run_id>/`."""
    return DataDir(data_dir).runs


def sweep_partial_runs(data_dir: Path) -> int:
    """Delete half-written run folders left by a crash (one pipeline per data dir at a time)."""
    partial = list(runs_dir(data_dir).glob(".*")) if runs_dir(data_dir).exists() else []
    for folder in partial:
        shutil.rmtree(folder, ignore_errors=True)
    return len(partial)


def finished_on_disk(data_dir: Path, run: PlannedRun) -> dict[str, Any] | None:
    """The result a run folder holds, if the run completed (folders appear only when complete)."""
    path = runs_dir(data_dir) / run.run_id / "result.json"
    return json.loads(path.read_text())["result"] if path.exists() else None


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
        con.execute("delete from runs where run_id = $id", {"id": run.run_id})
        con.execute("delete from run_epochs where run_id = $id", {"id": run.run_id})
        names = ", ".join(f'"{k}"' for k in row)
        con.execute(f"insert into runs ({names}) values ({', '.join(f'${k}' for k in row)})", row)
        history_file = Path(result["folder"]) / "history.parquet" if result else None
        if history_file is not None and history_file.exists():
            history = pl.read_parquet(history_file, glob=False)
            con.register("new_epochs", history.with_columns(pl.lit(run.run_id).alias("run_id")))
            con.execute("insert into run_epochs by name select * from new_epochs")
            con.unregister("new_epochs")


def create_run_tables(con: duckdb.DuckDBPyConnection) -> None:
    """`runs` and `run_epochs`, created or brought up to the current columns."""
    _rename_order_column(con)
    con.execute(RUNS_DDL)
    for statement in RUNS_MIGRATIONS:
        con.execute(statement)
    con.execute(EPOCHS_DDL)
    warehouse.build(con, "stg_runs", {})


def _rename_order_column(con: duckdb.DuckDBPyConnection) -> None:
    """Warehouses from before 2026-12 call the physics order `order`, an SQL keyword."""
    old = (
        "select count(*) from duckdb_columns() where table_name = 'runs' and column_name = 'order'"
    )
    if warehouse.scalar(con, old):
        con.execute('alter table runs rename column "order" to physics_order')


def latest_runs(con: duckdb.DuckDBPyConnection) -> dict[tuple, dict[str, Any]]:
    """The latest completed model run of each grid point, as a row."""
    if not warehouse.has_relation(con, "stg_runs"):
        return {}
    rows = con.sql("select * from stg_runs where kind = 'model' order by finished_at")
    return {
        _spec_key(r | {"context": r.get("context") or "none"}): r
        for r in rows.to_arrow_table().to_pylist()
    }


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
    """Point the `stg_predictions` view at every completed run's predictions file."""
    create_run_tables(con)
    rows = con.execute("select run_id from stg_runs order by run_id")
    files = [f"{RUNS}/{run_id}/predictions.parquet" for (run_id,) in rows.fetchall()]
    if not files:
        con.execute("drop view if exists stg_predictions")
        return
    warehouse.build(con, "stg_predictions", {"prediction_files": files})


def plan_text(data_dir: Path, runs: list[PlannedRun], data_version: str, done: set[str]) -> str:
    """The plan table: each run done, or to train and why (against the warehouse's runs)."""
    path = Path(data_dir) / warehouse.WAREHOUSE_FILE
    earlier: dict[tuple, dict[str, Any]] = {}
    if path.exists():
        with warehouse.connect(Path(data_dir), read_only=True) as con:
            earlier = latest_runs(con)
    reasons = {r.run_id: _reason(r, data_version, earlier) for r in runs}
    return describe_plan(runs, done, reasons)


def _reason(run: PlannedRun, data_version: str, earlier: dict[tuple, dict[str, Any]]) -> str:
    if run.trained_from:
        return f"scored with {run.trained_from}'s model"
    if run.kind == "ensemble":
        return f"the mean of {len(run.members)} seeds' models"
    return why_train(run, data_version, earlier.get(spec_key(run)))


def training_plan(config: Config, data_dir: Path) -> dict[str, str]:
    """What `train` would do, changing nothing: the data version and the plan table."""
    version, _ = current_windows(data_dir, config.grid.horizons)
    runs = expand_grid(config, version)
    done = {r.run_id for r in runs if finished_on_disk(data_dir, r)}
    return {"data_version": version, "plan": plan_text(data_dir, runs, version, done)}


class GridFailed(RuntimeError):
    """Some runs failed; the others finished, were recorded, scored and reported."""


def failed_runs_text(failed: dict[str, str], total: int) -> str:
    """`2 of 16 runs failed: RUN (ERROR); RUN (ERROR)`, each error cut to one short line."""
    each = "; ".join(f"{run_id} ({one_line(error, 160)})" for run_id, error in failed.items())
    return f"{len(failed)} of {total} runs failed: {each}"


def current_windows(data_dir: Path, horizons: list[int]) -> tuple[str, PreparedWindows]:
    """The published data version and a reference to its windows, shaped as the data says;
    refused, naming both, when the configured `horizons` are not all among the version's."""
    with warehouse.connect(Path(data_dir), read_only=True) as con:
        version = current_version(con)
    if version is None:
        raise warehouse.StageError("no prepared data: run `vessel-pinn prepare` first")
    folder = str(prepared_dir(Path(data_dir), version))
    facts = load_prepared(folder)  # the data's own window shape, whatever the config says now
    missing = sorted(set(horizons) - set(facts.horizons))
    if missing:
        raise warehouse.StageError(
            f"grid.horizons {sorted(horizons)} asks for {missing} steps, which data version "
            f"{version} has no windows for (its prepared.json: horizons {facts.horizons}): add "
            "them to windows.horizons and prepare again, or leave them out of grid.horizons"
        )
    shape = (facts.input_steps, facts.step_s, tuple(facts.horizons))
    return version, PreparedWindows(folder, *shape)


@task(task_run_name="current-windows")
def current_windows_task(data_dir: Path, horizons: list[int]) -> tuple[str, PreparedWindows]:
    """Prefect task over `current_windows`."""
    return current_windows(data_dir, horizons)


@task(task_run_name="record-{run.run_id}")
def record_task(
    data_dir: Path, run: PlannedRun, version: str, result: dict | None, error: str | None
) -> None:
    """Write one run's outcome to the warehouse (the flow process is its only writer)."""
    evidence = evidence_file(runs_dir(data_dir) / run.run_id) if error else None
    with warehouse.connect(Path(data_dir)) as con:
        record_run(con, run, version, result, error, evidence and str(evidence))
