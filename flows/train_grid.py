"""The training grid flow: plan runs, fan them out to workers, record each, then evaluate."""

import time
from pathlib import Path
from typing import Any

from prefect import flow, unmapped
from prefect.artifacts import create_progress_artifact, update_progress_artifact
from prefect.futures import as_completed

from flows.runners import task_runner
from tasks import progress
from tasks.config import Config, TrainConfig
from tasks.evaluate.rescoring import rescore_run_task
from tasks.evaluate.scoring import evaluate_task
from tasks.evaluate.seed_ensembles import ensemble_run_task
from tasks.runs.folder import runs_dir, sweep_partial_runs
from tasks.runs.planned import PlannedRun
from tasks.runs.record import finished_on_disk
from tasks.runs.spec import PreparedWindows
from tasks.train.grid import expand_grid
from tasks.train.plan import (
    GridFailed,
    current_windows_task,
    failed_runs_text,
    record_task,
    training_plan,
)
from tasks.train.train import init_worker, train_run_task


class _Tracker:
    """The grid's progress: a Prefect artifact and a progress line per finished run."""

    def __init__(self, total: int) -> None:
        self.total, self.done = total, 0
        self.artifact = create_progress_artifact(
            0.0, key="grid-progress", description=f"{total} runs"
        )

    def finished(self, run: PlannedRun, failed: bool) -> None:
        self.done += 1
        update_progress_artifact(self.artifact, 100.0 * self.done / self.total)
        outcome = "failed" if failed else "done"
        progress.report(f"{progress.bar(self.done, self.total)} runs  ({run.run_id} {outcome})")


def _map_and_record(
    task: Any, runs: list[PlannedRun], args: tuple, data_dir: Path, version: str, tracker: _Tracker
) -> dict[str, str]:
    """Map `task` over the runs (then `args`) and record each as it finishes, a failure too,
    with its error; the failed runs' errors by run id."""
    if not runs:
        return {}
    futures = task.map([r.run_id for r in runs], [r.spec for r in runs], *args)
    by_future = {id(f): run for f, run in zip(futures, runs, strict=True)}
    failed = {}
    for future in as_completed(futures):
        run = by_future[id(future)]
        try:
            record_task(data_dir, run, version, future.result(), None)
        except Exception as exc:  # a failed run is recorded and does not stop the others
            failed[run.run_id] = f"{type(exc).__name__}: {exc}"
            record_task(data_dir, run, version, None, failed[run.run_id])
        tracker.finished(run, run.run_id in failed)
    return failed


@flow(name="grid", log_prints=False)
def grid_flow(
    runs: list[PlannedRun],
    windows: PreparedWindows,
    config: TrainConfig,
    data_dir: Path,
    version: str,
) -> dict[str, str]:
    """Train `runs` on the flow's task runner, then score the shorter horizons' runs with
    their models (`[grid] shared_horizons`), then average each point's seeds (`[grid]
    seed_ensembles`), recording each as it finishes; the failed runs' errors by run id."""
    folder, tracker = str(runs_dir(data_dir)), _Tracker(len(runs))
    shared = unmapped(windows), unmapped(config), unmapped(folder)
    trained = [r for r in runs if r.trained_from is None and r.kind == "model"]
    failed = _map_and_record(train_run_task, trained, shared, data_dir, version, tracker)
    failed |= _fail_dependents(runs, failed, data_dir, version, tracker)
    scored = [r for r in runs if r.trained_from is not None and r.run_id not in failed]
    sources = ([r.trained_from for r in scored],)
    failed |= _map_and_record(
        rescore_run_task, scored, shared + sources, data_dir, version, tracker
    )
    failed |= _fail_dependents(runs, failed, data_dir, version, tracker)
    averaged = [r for r in runs if r.kind == "ensemble" and r.run_id not in failed]
    members = ([r.members for r in averaged],)
    return failed | _map_and_record(
        ensemble_run_task, averaged, shared + members, data_dir, version, tracker
    )


def _fail_dependents(
    runs: list[PlannedRun], failed: dict[str, str], data_dir: Path, version: str, tracker: _Tracker
) -> dict[str, str]:
    """Record as failed the runs not yet recorded that need a failed run's model; their errors."""
    lost = {}
    for run in runs:
        needs = [n for n in (run.trained_from, *run.members) if n in failed]
        if needs and run.run_id not in failed:
            lost[run.run_id] = f"its model's run {needs[0]} failed"
            record_task(data_dir, run, version, None, lost[run.run_id])
            tracker.finished(run, True)
    return lost


@flow(name="train", log_prints=False)
def train_flow(
    config: Config, data_dir: Path, plan_only: bool = False, raise_failed: bool = True
) -> dict:
    """Expand the grid, train what is missing, evaluate what completed; fail after all that if
    any run failed (unless not `raise_failed`: the caller reports first, then fails)."""
    if plan_only:
        return {**training_plan(config, data_dir), "trained": 0}
    version, windows = current_windows_task(data_dir, config.grid.horizons)
    runs = expand_grid(config, version)
    sweep_partial_runs(data_dir)
    done = {r.run_id: result for r in runs if (result := finished_on_disk(data_dir, r))}
    for run in runs:
        if run.run_id in done:
            record_task(data_dir, run, version, done[run.run_id], None)
    todo = [r for r in runs if r.run_id not in done]
    failed = (
        grid_flow.with_options(task_runner=task_runner(config.executor, init_worker))(
            todo, windows, config.train, data_dir, version
        )
        if todo
        else {}
    )
    completed = [r.run_id for r in runs if r.run_id not in failed]
    started = time.perf_counter()
    metrics = evaluate_task(data_dir, version, windows, sorted(config.grid.horizons), completed)
    if failed and raise_failed:
        raise GridFailed(failed_runs_text(failed, len(runs)) + " (see `vessel-pinn status`)")
    summary = {"data_version": version, "runs": len(runs), "trained": len(todo)}
    evaluated = {"metric_rows": metrics, "evaluate_s": time.perf_counter() - started}
    return summary | evaluated | {"failed": failed}
