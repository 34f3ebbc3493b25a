"""Training one run: a deterministic, early-stopped fit with an optional physics loss."""

import copy
import time
from dataclasses import asdict
from pathlib import Path

import torch

from models import count_parameters
from models.gaussian import outputs_per_step
from tasks import progress
from tasks.config import TrainConfig
from tasks.lazy_task import task
from tasks.runs.evidence import keeping_evidence
from tasks.runs.folder import RunFolder
from tasks.runs.forecasts import forecast_run, new_model
from tasks.runs.objective import (
    Fit,
    losses,
    objective,
    seed_everything,
    step_weights,
    training_device,
    validate,
)
from tasks.runs.run_data import RunSplit, batches, encoding_for, load_split
from tasks.runs.spec import PreparedWindows, RunSpec, TrainResult


def epoch_order(pool: int, epoch_windows: int | None, generator: torch.Generator) -> torch.Tensor:
    """One epoch's rows of the pool: a fresh seeded draw of `epoch_windows`, without replacement.

    The whole permutation is drawn either way, so the generator advances alike with or without
    a draw, and a run without `epoch_windows` trains exactly as before.
    """
    return torch.randperm(pool, generator=generator)[:epoch_windows]


def _train_epoch(
    model: torch.nn.Module,
    optimizer: torch.optim.Optimizer,
    split: RunSplit,
    fit: Fit,
    generator: torch.Generator,
) -> tuple[float, float]:
    model.train()
    config, gain = fit.config, fit.encoding.gain
    order = epoch_order(len(split.rows), config.epoch_windows, generator)
    data_sum = physics_sum = torch.zeros((), device=config.device)
    for x, y, _, targets in batches(split, order, config.batch_size, fit.encoding, config.device):
        fitted, physics, _ = losses(model, x, y, targets, gain, config, fit.weights)
        optimizer.zero_grad(set_to_none=True)
        objective(fitted, physics, fit.spec.lam).backward()
        if config.grad_clip_norm > 0:
            torch.nn.utils.clip_grad_norm_(model.parameters(), config.grad_clip_norm)
        optimizer.step()
        data_sum = data_sum + fitted.detach() * len(x)  # summed on-device: no sync per batch
        if physics is not None:
            physics_sum = physics_sum + physics.detach() * len(x)
    return data_sum.item() / len(order), physics_sum.item() / len(order)


def _epoch_row(epoch: int, losses: tuple[float, ...], lr: float, seconds: float) -> dict:
    """One epoch of `history.parquet`: train data and physics loss, validation loss and ADE."""
    names = ("train_data_loss", "train_physics_loss", "val_loss", "val_ade_m")
    return {"epoch": epoch} | dict(zip(names, losses, strict=True)) | {"lr": lr, "seconds": seconds}


def _fit(
    model: torch.nn.Module, train: RunSplit, validation: RunSplit, fit: Fit
) -> tuple[list[dict], int, tuple[float, float]]:
    """Epochs until early stopping; the best weights are loaded back. Returns the history, the
    best epoch and the untrained model's validation loss and ADE: epoch 0, the start (constant
    velocity, or the lanes baseline), is the best unless an epoch beats it on validation."""
    spec, config = fit.spec, fit.config
    start = validate(model, validation, fit)
    optimizer = torch.optim.Adam(model.parameters(), lr=config.learning_rate)
    plateau = torch.optim.lr_scheduler.ReduceLROnPlateau(
        optimizer, factor=config.lr_factor, patience=config.lr_patience
    )
    generator = torch.Generator().manual_seed(spec.seed)
    history, best, best_state, waited = [], (start[0], 0), copy.deepcopy(model.state_dict()), 0
    for epoch in range(1, config.epochs + 1):
        started = time.perf_counter()
        fitted, physics = _train_epoch(model, optimizer, train, fit, generator)
        val_loss, val_ade = validate(model, validation, fit)
        lr = optimizer.param_groups[0]["lr"]
        plateau.step(val_loss)
        losses_now = (fitted, physics, val_loss, val_ade)
        history.append(_epoch_row(epoch, losses_now, lr, time.perf_counter() - started))
        progress.report(
            f"  {spec.architecture} {spec.size} {spec.target} order {spec.physics_order} "
            f"λ {spec.lam:g}: epoch {epoch}/{config.epochs}, val ADE {val_ade:,.0f} m"
        )
        if val_loss < best[0]:
            best, best_state, waited = (val_loss, epoch), copy.deepcopy(model.state_dict()), 0
        else:
            waited += 1
            if waited >= config.patience:
                break
    model.load_state_dict(best_state)
    return history, best[1], start


def train_one(
    spec: RunSpec, windows: PreparedWindows, config: TrainConfig, out_dir: Path
) -> TrainResult:
    """Train, restore the best epoch, predict the test windows; write the run folder atomically."""
    started = time.perf_counter()
    seed_everything(spec.seed, config.threads)
    config = config.model_copy(update={"device": training_device(config.device)})
    weights = step_weights(spec.loss_horizons, spec.model_horizon)
    weights = None if weights is None else weights.to(config.device)
    fit = Fit(spec, config, encoding_for(windows, spec), weights)
    draws = config.epoch_windows * config.epochs if config.epoch_windows else None
    train = load_split(windows, "train", spec, config.max_train_windows, fit.encoding, draws)
    validation = load_split(windows, "validation", spec, config.validation_limit(), fit.encoding)
    test = load_split(windows, "test", spec, None, fit.encoding)
    outputs = outputs_per_step(config.output)
    detached = config.gaussian_mean == "data_loss"  # the likelihood moves only the covariance
    model = new_model(spec, fit.encoding, outputs, detached).to(config.device)
    history, best_epoch, start = _fit(model, train, validation, fit)
    regions, predictions, vessels = forecast_run(
        model, validation, test, fit.encoding, config.device, spec.horizon
    )
    best = history[best_epoch - 1] if best_epoch else {"val_loss": start[0], "val_ade_m": start[1]}
    result = TrainResult(
        epochs=len(history),
        best_epoch=best_epoch,
        seconds=time.perf_counter() - started,
        val_loss=float(best["val_loss"]),
        val_ade_m=float(best["val_ade_m"]),
        parameters=count_parameters(model),
        folder=str(out_dir),
    )
    with RunFolder(Path(out_dir)).writing() as staged:
        staged.save_model(model.state_dict())
        staged.write_history(history)
        staged.write(predictions, regions, vessels)
        staged.write_result({"spec": asdict(spec), "result": asdict(result)})
    return result


def init_worker(threads: int = 1) -> None:
    """Worker-process initializer: one torch thread (2 × 2 threads ran 3.7× slower than 2 × 1)."""
    torch.set_num_threads(threads)


@task(task_run_name="train-{run_id}")
def train_run_task(
    run_id: str, spec: RunSpec, windows: PreparedWindows, config: TrainConfig, runs_dir: str
) -> dict:
    """Prefect task over `train_one`, writing `<runs_dir>/<run_id>/` (`error.log` if it fails)."""
    with keeping_evidence(Path(runs_dir) / run_id):
        return asdict(train_one(spec, windows, config, Path(runs_dir) / run_id))
