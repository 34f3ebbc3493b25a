"""Training one run: a deterministic, early-stopped fit with an optional physics loss."""

import copy
import hashlib
import json
import os
import shutil
import time
from collections.abc import Iterator
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np
import polars as pl
import torch
from prefect import task
from torch.nn import functional as F

from models import build_model, count_parameters
from models.physics import PhysicsTargets, displacements, physics_targets
from models.registry import ModelShape
from tasks import progress
from tasks.config import TrainConfig
from tasks.datasets import WindowDataset
from tasks.geodesy import haversine_m
from tasks.scaling import MinMaxScaler, load_scaler


@dataclass(frozen=True)
class RunSpec:
    """One point of the grid."""

    architecture: str
    size: str
    order: int  # 0: no physics loss, 1: Euler + Taylor midpoint, 2: Heun
    lam: float
    horizon: int
    seed: int
    earth: str = "small_angle"
    kinematics: str = "hold"

    def digest(self) -> str:
        """A stable hash of the spec's fields."""
        return hashlib.sha256(json.dumps(asdict(self), sort_keys=True).encode()).hexdigest()[:12]


@dataclass(frozen=True)
class PreparedWindows:
    """A reference to a published data version: its folder, window length and grid step."""

    folder: str
    input_steps: int
    step_s: float


@dataclass(frozen=True)
class TrainResult:
    """What a finished run reports; its files are in `folder`."""

    epochs: int
    best_epoch: int
    seconds: float
    val_loss: float
    val_ade_m: float
    parameters: int
    folder: str


@dataclass
class _Split:
    data: WindowDataset
    rows: np.ndarray
    targets: PhysicsTargets | None


def _deterministic(seed: int, threads: int) -> None:
    torch.manual_seed(seed)
    np.random.seed(seed % 2**32)
    torch.set_num_threads(threads)
    torch.use_deterministic_algorithms(True)


def _load(
    windows: PreparedWindows, split: str, spec: RunSpec, limit: int | None, scaler: MinMaxScaler
) -> _Split:
    data = WindowDataset(Path(windows.folder), split, spec.horizon, windows.input_steps)
    if len(data) == 0:
        raise ValueError(
            f"no {split} windows of horizon {spec.horizon} in {windows.folder}: "
            "is the horizon in windows.horizons, and are the segments long enough?"
        )
    rows = np.arange(len(data))
    if limit is not None and len(rows) > limit:
        rows = np.sort(np.random.default_rng(spec.seed).choice(rows, size=limit, replace=False))
    targets = None
    if spec.order > 0:
        _, _, state = data.batch(rows)
        targets = physics_targets(
            state, spec.horizon, windows.step_s, spec.order, spec.earth, spec.kinematics, scaler
        )
    return _Split(data, rows, targets)


CHUNK_BATCHES = 64  # gather this many batches at once: fewer, larger copies than per batch


def _batches(
    split: _Split, positions: torch.Tensor, batch_size: int, device: str
) -> Iterator[tuple[torch.Tensor, torch.Tensor, torch.Tensor | None]]:
    """x (B, W_in, 6), y (B, H, 2) and physics offsets (B, H, 2) or None, in `positions` order."""
    chunk = batch_size * CHUNK_BATCHES
    for first in range(0, len(positions), chunk):
        idx = positions[first : first + chunk]
        x, y, _ = split.data.batch(split.rows[idx.numpy()])
        x, y = x.to(device), y.to(device)
        offsets = None if split.targets is None else split.targets.select(idx, device).offsets
        for start in range(0, len(idx), batch_size):
            end = start + batch_size
            yield x[start:end], y[start:end], None if offsets is None else offsets[start:end]


def _losses(
    model: torch.nn.Module, x: torch.Tensor, y: torch.Tensor, offsets: torch.Tensor | None
) -> tuple[torch.Tensor, torch.Tensor | None, torch.Tensor]:
    """Data loss, physics loss (None without physics) and the predictions of one batch."""
    pred = model(x)  # (B, H, 2)
    data_loss = F.mse_loss(pred, y)
    if offsets is None:
        return data_loss, None, pred
    # 2 × the mean over batch, steps and coordinates = the mean over batch and steps of r_x² + r_y²
    return data_loss, 2 * F.mse_loss(displacements(pred), offsets), pred


def _train_epoch(
    model: torch.nn.Module,
    optimizer: torch.optim.Optimizer,
    split: _Split,
    spec: RunSpec,
    config: TrainConfig,
    generator: torch.Generator,
) -> tuple[float, float]:
    model.train()
    order = torch.randperm(len(split.rows), generator=generator)
    data_sum = physics_sum = torch.zeros((), device=config.device)
    for x, y, offsets in _batches(split, order, config.batch_size, config.device):
        data_loss, physics, _ = _losses(model, x, y, offsets)
        optimizer.zero_grad(set_to_none=True)
        _objective(data_loss, physics, spec.lam).backward()
        optimizer.step()
        data_sum = data_sum + data_loss.detach() * len(x)  # summed on-device: no sync per batch
        if physics is not None:
            physics_sum = physics_sum + physics.detach() * len(x)
    return data_sum.item() / len(order), physics_sum.item() / len(order)


def _objective(data_loss: torch.Tensor, physics: torch.Tensor | None, lam: float) -> torch.Tensor:
    """L = L_data + λ L_phy (just L_data without physics)."""
    return data_loss if physics is None else data_loss + lam * physics


@torch.no_grad()
def _validate(
    model: torch.nn.Module, split: _Split, spec: RunSpec, config: TrainConfig, scaler: MinMaxScaler
) -> tuple[float, float]:
    """Validation loss (the training objective) and ADE in metres."""
    model.eval()
    loss_sum, ade_sum = 0.0, 0.0
    for x, y, offsets in _batches(split, torch.arange(len(split.rows)), 1024, config.device):
        data_loss, physics, pred = _losses(model, x, y, offsets)
        loss_sum += _objective(data_loss, physics, spec.lam).item() * len(x)
        ade_sum += _ade_m(pred.cpu().numpy(), y.cpu().numpy(), scaler).sum()
    return loss_sum / len(split.rows), ade_sum / len(split.rows)


def _ade_m(pred: np.ndarray, truth: np.ndarray, scaler: MinMaxScaler) -> np.ndarray:
    """Per-window mean haversine distance (m) between scaled predictions and targets."""
    p, t = scaler.unscale(pred, slice(0, 2)), scaler.unscale(truth, slice(0, 2))
    return haversine_m(p[..., 0], p[..., 1], t[..., 0], t[..., 1]).mean(axis=1)


def _fit(
    model: torch.nn.Module,
    train: _Split,
    validation: _Split,
    spec: RunSpec,
    config: TrainConfig,
    scaler: MinMaxScaler,
) -> tuple[list[dict], int]:
    """Epochs until early stopping; the best weights are loaded back. Returns the history."""
    optimizer = torch.optim.Adam(model.parameters(), lr=config.learning_rate)
    plateau = torch.optim.lr_scheduler.ReduceLROnPlateau(
        optimizer, factor=config.lr_factor, patience=config.lr_patience
    )
    generator = torch.Generator().manual_seed(spec.seed)
    history, best, best_state, waited = [], (float("inf"), 0), None, 0
    for epoch in range(1, config.epochs + 1):
        started = time.perf_counter()
        data_loss, physics = _train_epoch(model, optimizer, train, spec, config, generator)
        val_loss, val_ade = _validate(model, validation, spec, config, scaler)
        lr = optimizer.param_groups[0]["lr"]
        plateau.step(val_loss)
        history.append(
            {
                "epoch": epoch,
                "train_data_loss": data_loss,
                "train_physics_loss": physics,
                "val_loss": val_loss,
                "val_ade_m": val_ade,
                "lr": lr,
                "seconds": time.perf_counter() - started,
            }
        )
        progress.report(
            f"  {spec.architecture} {spec.size} order {spec.order} λ {spec.lam:g}: epoch {epoch}/"
            f"{config.epochs}, val ADE {val_ade:,.0f} m"
        )
        if val_loss < best[0]:
            best, best_state, waited = (val_loss, epoch), copy.deepcopy(model.state_dict()), 0
        else:
            waited += 1
            if waited >= config.patience:
                break
    model.load_state_dict(best_state)
    return history, best[1]


@torch.no_grad()
def _predict(
    model: torch.nn.Module, test: _Split, scaler: MinMaxScaler, device: str
) -> pl.DataFrame:
    """Denormalised predicted and observed lat/lon of every test window and step."""
    model.eval()
    frames = []
    for start in range(0, len(test.rows), 1024):
        rows = test.rows[start : start + 1024]
        x, y, _ = test.data.batch(rows)
        pred = scaler.unscale(model(x.to(device)).cpu().numpy(), slice(0, 2))
        true = scaler.unscale(y.numpy(), slice(0, 2))
        steps = pred.shape[1]
        frames.append(
            pl.DataFrame(
                {
                    "window_id": np.repeat(test.data.window_ids(rows), steps),
                    "step": np.tile(np.arange(1, steps + 1, dtype=np.int32), len(rows)),
                    "lat": pred[..., 0].ravel(),
                    "lon": pred[..., 1].ravel(),
                    "lat_true": true[..., 0].ravel(),
                    "lon_true": true[..., 1].ravel(),
                }
            )
        )
    return pl.concat(frames)


def train_one(
    spec: RunSpec, windows: PreparedWindows, config: TrainConfig, out_dir: Path
) -> TrainResult:
    """Train, restore the best epoch, predict the test windows; write the run folder atomically."""
    started = time.perf_counter()
    _deterministic(spec.seed, config.threads)
    scaler = load_scaler(Path(windows.folder))
    train = _load(windows, "train", spec, config.max_train_windows, scaler)
    validation = _load(windows, "validation", spec, config.max_validation_windows, scaler)
    test = _load(windows, "test", spec, None, scaler)
    model = build_model(
        spec.architecture, spec.size, ModelShape(windows.input_steps, spec.horizon)
    ).to(config.device)
    history, best_epoch = _fit(model, train, validation, spec, config, scaler)
    out_dir = Path(out_dir)
    staging = out_dir.with_name(f".{out_dir.name}.tmp-{os.getpid()}")
    shutil.rmtree(staging, ignore_errors=True)
    staging.mkdir(parents=True)
    torch.save(model.state_dict(), staging / "model.pt")
    pl.DataFrame(history).write_parquet(staging / "history.parquet")
    _predict(model, test, scaler, config.device).write_parquet(staging / "predictions.parquet")
    best = history[best_epoch - 1]
    result = TrainResult(
        epochs=len(history),
        best_epoch=best_epoch,
        seconds=time.perf_counter() - started,
        val_loss=float(best["val_loss"]),
        val_ade_m=float(best["val_ade_m"]),
        parameters=count_parameters(model),
        folder=str(out_dir),
    )
    (staging / "result.json").write_text(
        json.dumps({"spec": asdict(spec), "result": asdict(result)}, indent=1)
    )
    shutil.rmtree(out_dir, ignore_errors=True)
    os.replace(staging, out_dir)
    return result


def init_worker(threads: int = 1) -> None:
    """Worker-process initializer: one torch thread (2 × 2 threads ran 3.7× slower than 2 × 1)."""
    torch.set_num_threads(threads)


@task(task_run_name="train-{run_id}")
def train_run_task(
    run_id: str, spec: RunSpec, windows: PreparedWindows, config: TrainConfig, runs_dir: str
) -> dict:
    """Prefect task over `train_one`, writing `<runs_dir>/<run_id>/`."""
    return asdict(train_one(spec, windows, config, Path(runs_dir) / run_id))
