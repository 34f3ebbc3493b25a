"""Runs scored from models already trained: a shorter horizon's, and what both kinds share."""

import time
from collections.abc import Callable
from dataclasses import asdict, replace
from pathlib import Path

import polars as pl
import torch

from models.ensemble import SeedMean
from tasks.config import TrainConfig
from tasks.lazy_task import task
from tasks.runs.evidence import keeping_evidence
from tasks.runs.folder import RunFolder, StagedRun
from tasks.runs.forecasts import forecast_run, load_model
from tasks.runs.objective import Fit, seed_everything, training_device
from tasks.runs.objective import validate as validation_scores
from tasks.runs.regions import Regions
from tasks.runs.run_data import encoding_for, load_split
from tasks.runs.spec import PreparedWindows, RunSpec, TrainResult


def score_models(
    spec: RunSpec, windows: PreparedWindows, config: TrainConfig, folders: list[RunFolder]
) -> tuple[torch.nn.Module, float, float, tuple[Regions, pl.DataFrame, pl.DataFrame]]:
    """The model of the run folder (of several: their mean) scored at `spec.horizon`: the model,
    validation loss and ADE, and (regions calibrated on validation, the test predictions, each
    validation vessel's ADE)."""
    seed_everything(spec.seed, config.threads)
    config = config.model_copy(update={"device": training_device(config.device)})
    scored = replace(spec, physics_order=0)  # scoring needs no physics targets
    fit = Fit(scored, config, encoding_for(windows, spec))
    validation = load_split(windows, "validation", scored, config.validation_limit(), fit.encoding)
    test = load_split(windows, "test", scored, None, fit.encoding)
    loaded = [load_model(spec, fit.encoding, folder) for folder in folders]
    model = (loaded[0] if len(loaded) == 1 else SeedMean(loaded)).to(config.device)
    val_loss, val_ade = validation_scores(model, validation, fit)
    scored = forecast_run(model, validation, test, fit.encoding, config.device, spec.horizon)
    return model, float(val_loss), float(val_ade), scored


def write_scored_run(
    folder: RunFolder,
    spec: RunSpec,
    put_model: Callable[[StagedRun], None],
    scored: tuple[Regions, pl.DataFrame, pl.DataFrame],
    result: TrainResult,
    source: dict,
) -> TrainResult:
    """A scored run's folder, written atomically: the model `put_model` writes, the test
    predictions, the regions, and `result.json` with `source` (what it was scored from)."""
    regions, predictions, vessels = scored
    with folder.writing() as staged:
        put_model(staged)
        staged.write(predictions, regions, vessels)
        staged.write_result({"spec": asdict(spec), "result": asdict(result)} | source)
    return result


def rescore_one(
    spec: RunSpec, windows: PreparedWindows, config: TrainConfig, trained: Path, out_dir: Path
) -> TrainResult:
    """Score the model in `trained` at `spec.horizon` ≤ its own: validation ADE (for the λ
    choice at this horizon) and test predictions, into a run folder written atomically."""
    started = time.perf_counter()
    trained_run = RunFolder(Path(trained))
    _, val_loss, val_ade, scored = score_models(spec, windows, config, [trained_run])
    source = trained_run.result()
    result = TrainResult(
        epochs=source["epochs"],
        best_epoch=source["best_epoch"],
        seconds=time.perf_counter() - started,
        val_loss=val_loss,
        val_ade_m=val_ade,
        parameters=source["parameters"],
        folder=str(out_dir),
    )
    return write_scored_run(
        RunFolder(Path(out_dir)),
        spec,
        lambda staged: staged.share_model(trained_run),  # the same weights: no second copy
        scored,
        result,
        {"trained_from": trained_run.run_id},
    )


@task(task_run_name="rescore-{run_id}")
def rescore_run_task(
    run_id: str,
    spec: RunSpec,
    windows: PreparedWindows,
    config: TrainConfig,
    runs_dir: str,
    trained_from: str,
) -> dict:
    """Prefect task over `rescore_one`, writing `<runs_dir>/<run_id>/` (`error.log` if it fails)."""
    runs = Path(runs_dir)
    with keeping_evidence(runs / run_id):
        return asdict(rescore_one(spec, windows, config, runs / trained_from, runs / run_id))
