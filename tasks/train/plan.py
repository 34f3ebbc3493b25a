"""The training plan: what `train` would do and why, the current windows, and a run's outcome."""

from pathlib import Path
from typing import Any

from tasks import warehouse
from tasks.config import Config
from tasks.dataset.facts import load_prepared
from tasks.dataset.version import current_version, prepared_dir
from tasks.lazy_task import task
from tasks.progress import one_line
from tasks.runs.folder import RunFolder
from tasks.runs.planned import PlannedRun
from tasks.runs.record import finished_on_disk, latest_runs, record_run, spec_key
from tasks.runs.spec import PreparedWindows
from tasks.train.grid import describe_plan, expand_grid, why_train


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
    evidence = RunFolder.of(data_dir, run.run_id).error_log() if error else None
    with warehouse.connect(Path(data_dir)) as con:
        record_run(con, run, version, result, error, evidence and str(evidence))
