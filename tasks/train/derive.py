"""Runs scored from models already trained: a shorter horizon's, and what both kinds share."""

import json
import os
import shutil
import time
from collections.abc import Callable
from dataclasses import asdict, replace
from pathlib import Path

import polars as pl
import torch

from models.ensemble import SeedMean
from tasks import atomic
from tasks.config import TrainConfig
from tasks.dataset.regions import Regions
from tasks.lazy_task import task
from tasks.train.evidence import keeping_evidence
from tasks.train.forecasts import forecast_run, load_model
from tasks.train.run_data import encoding_for, load_split
from tasks.train.specs import PreparedWindows, RunSpec, TrainResult
from tasks.train.train import Fit, seed_everything, training_device
from tasks.train.train import validate as validation_scores


def _link_or_copy(source: Path, target: Path) -> None:
    try:
        os.link(source, target)  # the same weights: no second copy on disk
    except OSError:
        shutil.copyfile(source, target)


def score_models(
    spec: RunSpec, windows: PreparedWindows, config: TrainConfig, folders: list[Path]
) -> tuple[torch.nn.Module, float, float, tuple[Regions, pl.DataFrame]]:
    """The model of the run folder (of several: their mean) scored at `spec.horizon`: the model,
    validation loss and ADE, and (regions calibrated on validation, the test predictions)."""
    seed_everything(spec.seed, config.threads)
    config = config.model_copy(update={"device": training_device(config.device)})
    scored = replace(spec, physics_order=0)  # scoring needs no physics targets
    fit = Fit(scored, config, encoding_for(windows, spec))
    validation = load_split(windows, "validation", scored, config.validation_limit(), fit.encoding)
    test = load_split(windows, "test", scored, None, fit.encoding)
    loaded = [load_model(spec, fit.encoding, Path(folder)) for folder in folders]
    model = (loaded[0] if len(loaded) == 1 else SeedMean(loaded)).to(config.device)
    val_loss, val_ade = validation_scores(model, validation, fit)
    regions, predictions = forecast_run(
        model, validation, test, fit.encoding, config.device, spec.horizon
    )
    return model, float(val_loss), float(val_ade), (regions, predictions)


def write_scored_run(
    out_dir: Path,
    spec: RunSpec,
    put_model: Callable[[Path], None],
    scored: tuple[Regions, pl.DataFrame],
    result: TrainResult,
    source: dict,
) -> TrainResult:
    """A scored run's folder, written atomically: the model `put_model` writes, the test
    predictions, the regions, and `result.json` with `source` (what it was scored from)."""
    regions, predictions = scored
    with atomic.replacing(Path(out_dir), folder=True) as staging:
        put_model(staging / "model.pt")
        predictions.write_parquet(staging / "predictions.parquet")
        regions.write(staging)
        record = {"spec": asdict(spec), "result": asdict(result)} | source
        (staging / "result.json").write_text(json.dumps(record, indent=1))
    return result


def derive_one(
    spec: RunSpec, windows: PreparedWindows, config: TrainConfig, trained: Path, out_dir: Path
) -> TrainResult:
    """Score the model in `trained` at `spec.horizon` ≤ its own: validation ADE (for the λ
    choice at this horizon) and test predictions, into a run folder written atomically."""
    started = time.perf_counter()
    _, val_loss, val_ade, scored = score_models(spec, windows, config, [trained])
    source = json.loads((Path(trained) / "result.json").read_text())["result"]
    result = TrainResult(
        epochs=source["epochs"],
        best_epoch=source["best_epoch"],
        seconds=time.perf_counter() - started,
        val_loss=val_loss,
        val_ade_m=val_ade,
        parameters=source["parameters"],
        folder=str(out_dir),
    )
    weights = Path(trained) / "model.pt"
    return write_scored_run(
        out_dir,
        spec,
        lambda target: _link_or_copy(weights, target),
        scored,
        result,
        {"trained_from": Path(trained).name},
    )


@task(task_run_name="score-{run_id}")
def derive_run_task(
    run_id: str,
    spec: RunSpec,
    windows: PreparedWindows,
    config: TrainConfig,
    runs_dir: str,
    trained_from: str,
) -> dict:
    """Prefect task over `derive_one`, writing `<runs_dir>/<run_id>/` (`error.log` if it fails)."""
    runs = Path(runs_dir)
    with keeping_evidence(runs / run_id):
        return asdict(derive_one(spec, windows, config, runs / trained_from, runs / run_id))
