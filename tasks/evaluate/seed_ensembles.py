"""A seed ensemble's run: the mean of its members' trained models, scored like any run."""

import time
from dataclasses import asdict
from pathlib import Path

from tasks.config import TrainConfig
from tasks.evaluate.rescoring import score_models, write_scored_run
from tasks.lazy_task import task
from tasks.runs.evidence import keeping_evidence
from tasks.runs.folder import RunFolder
from tasks.runs.spec import PreparedWindows, RunSpec, TrainResult


def ensemble_one(
    spec: RunSpec,
    windows: PreparedWindows,
    config: TrainConfig,
    members: list[Path],
    out_dir: Path,
) -> TrainResult:
    """Average the models of the `members` run folders (the seeds of `spec`): validation ADE
    (for the λ choice), regions calibrated on validation and test predictions, into a run folder
    written atomically; its `model.pt` holds every member's weights."""
    started = time.perf_counter()
    folders = [RunFolder(Path(m)) for m in members]
    model, val_loss, val_ade, scored = score_models(spec, windows, config, folders)
    sources = [folder.result() for folder in folders]
    result = TrainResult(
        epochs=0,  # trained nothing: its members' epochs are in their rows
        best_epoch=0,
        seconds=time.perf_counter() - started,
        val_loss=val_loss,
        val_ade_m=val_ade,
        parameters=sum(s["parameters"] for s in sources),
        folder=str(out_dir),
    )
    state = model.cpu().state_dict()
    return write_scored_run(
        RunFolder(Path(out_dir)),
        spec,
        lambda staged: staged.save_model(state),
        scored,
        result,
        {"members": [folder.run_id for folder in folders]},
    )


@task(task_run_name="average-{run_id}")
def ensemble_run_task(
    run_id: str,
    spec: RunSpec,
    windows: PreparedWindows,
    config: TrainConfig,
    runs_dir: str,
    members: tuple[str, ...],
) -> dict:
    """Prefect task over `ensemble_one`, writing `<runs_dir>/<run_id>/` (`error.log` if it
    fails)."""
    runs = Path(runs_dir)
    with keeping_evidence(runs / run_id):
        members_dirs = [runs / m for m in members]
        return asdict(ensemble_one(spec, windows, config, members_dirs, runs / run_id))
