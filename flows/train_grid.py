"""The training grid flow: plan runs, fan them out to workers, record each, then evaluate."""

from pathlib import Path

from prefect import flow, unmapped
from prefect.artifacts import create_progress_artifact, update_progress_artifact
from prefect.futures import as_completed

from flows.runners import task_runner
from tasks import progress
from tasks.config import Config, TrainConfig
from tasks.evaluate.scoring import evaluate_task
from tasks.train.grid import PlannedRun, expand_grid
from tasks.train.runs import (
    GridFailed,
    current_windows_task,
    finished_on_disk,
    record_task,
    runs_dir,
    sweep_partial_runs,
    training_plan,
)
from tasks.train.specs import PreparedWindows
from tasks.train.train import init_worker, train_run_task


@flow(name="grid", log_prints=False)
def grid_flow(
    runs: list[PlannedRun],
    windows: PreparedWindows,
    config: TrainConfig,
    data_dir: Path,
    version: str,
) -> list[str]:
    """Train `runs` on the flow's task runner, recording each as it finishes; failed run ids."""
    futures = train_run_task.map(
        [r.run_id for r in runs],
        [r.spec for r in runs],
        unmapped(windows),
        unmapped(config),
        unmapped(str(runs_dir(data_dir))),
    )
    by_future = {id(f): run for f, run in zip(futures, runs, strict=True)}
    tracker = create_progress_artifact(0.0, key="grid-progress", description=f"{len(runs)} runs")
    failed = []
    for done, future in enumerate(as_completed(futures), start=1):
        run = by_future[id(future)]
        try:
            record_task(data_dir, run, version, future.result(), None)
        except Exception as exc:  # a failed run is recorded and does not stop the others
            record_task(data_dir, run, version, None, f"{type(exc).__name__}: {exc}")
            failed.append(run.run_id)
        update_progress_artifact(tracker, 100.0 * done / len(runs))
        outcome = "failed" if run.run_id in failed else "done"
        progress.report(f"{progress.bar(done, len(runs))} runs  ({run.run_id} {outcome})")
    return failed


@flow(name="train", log_prints=False)
def train_flow(config: Config, data_dir: Path, plan_only: bool = False) -> dict:
    """Expand the grid, train what is missing, evaluate; fail after all runs if any failed."""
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
        else []
    )
    metrics = evaluate_task(
        data_dir, version, windows, sorted(config.grid.horizons), [r.run_id for r in runs]
    )
    if failed:
        raise GridFailed(
            f"{len(failed)} of {len(runs)} runs failed: {', '.join(failed)} (see the runs table)"
        )
    return {
        "data_version": version,
        "runs": len(runs),
        "trained": len(todo),
        "metric_rows": metrics,
    }
