"""Training one run: a deterministic, early-stopped fit with an optional physics loss."""

import copy
import json
import os
import time
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np
import polars as pl
import torch

from models import count_parameters
from models.gaussian import forecast, nll_per_step, outputs_per_step
from models.geodesy import haversine_m
from models.physics import PhysicsTargets, physics_loss
from tasks import atomic, progress
from tasks.config import TrainConfig
from tasks.dataset.encoding import Encoding
from tasks.lazy_task import task
from tasks.train.evidence import keeping_evidence
from tasks.train.forecasts import forecast_run, new_model
from tasks.train.run_data import RunSplit, batches, encoding_for, epoch_order, load_split
from tasks.train.specs import PreparedWindows, RunSpec, TrainResult


def training_device(setting: str) -> str:
    """`[train] device` as torch names it: `auto` is `cuda` where a GPU is visible, else `cpu`."""
    if setting == "auto":
        return "cuda" if torch.cuda.is_available() else "cpu"
    if setting == "cuda" and not torch.cuda.is_available():
        raise RuntimeError('train.device = "cuda", but torch sees no GPU here (try "auto")')
    return setting


def seed_everything(seed: int, threads: int) -> None:
    """Seeded, deterministic torch on `threads` threads (cuBLAS too, on a GPU)."""
    os.environ.setdefault("CUBLAS_WORKSPACE_CONFIG", ":4096:8")  # deterministic cuBLAS on a GPU
    torch.manual_seed(seed)
    np.random.seed(seed % 2**32)
    torch.set_num_threads(threads)
    torch.use_deterministic_algorithms(True)


@dataclass(frozen=True)
class Fit:
    """What every step of one run needs besides the data."""

    spec: RunSpec
    config: TrainConfig
    encoding: Encoding
    weights: torch.Tensor | None = None  # (H,) per-step data-loss weights; None: every step alike


def step_weights(loss_horizons: tuple[int, ...] | None, steps: int) -> torch.Tensor | None:
    """Per-step weights (H,) summing to 1 that make the data loss the mean of each horizon's
    own loss (a shared model learns its early steps as much as its last); None: plain mean."""
    if not loss_horizons:
        return None
    step = torch.arange(1, steps + 1)
    return sum((step <= h).float() / h for h in loss_horizons) / len(loss_horizons)


def data_loss(
    pred: torch.Tensor, y: torch.Tensor, kind: str, weights: torch.Tensor | None = None
) -> torch.Tensor:
    """`mse` (the paper) or `distance`: the mean length of the error vector, which ADE averages;
    with `weights` (H,), the steps' means weighted instead of averaged."""
    if weights is not None:
        squared = (pred - y).pow(2)  # (B, H, 2)
        per_step = squared.mean(dim=-1) if kind == "mse" else torch.sqrt(squared.sum(-1) + 1e-12)
        return (per_step * weights).sum(dim=-1).mean()
    if kind == "mse":
        return torch.nn.functional.mse_loss(pred, y)
    return torch.sqrt((pred - y).pow(2).sum(dim=-1) + 1e-12).mean()  # ε: a finite gradient at 0


def gaussian_loss(
    pred: torch.Tensor,
    chol: torch.Tensor,
    y: torch.Tensor,
    config: TrainConfig,
    weights: torch.Tensor | None = None,
) -> torch.Tensor:
    """A Gaussian model's loss: its negative log-likelihood; with `gaussian_mean = "data_loss"`
    the mean learns by the point loss and the likelihood shapes only the covariance."""
    mean = pred.detach() if config.gaussian_mean == "data_loss" else pred
    per_step = nll_per_step(mean, chol, y)  # (B, H)
    nll = per_step.mean() if weights is None else (per_step * weights).sum(dim=-1).mean()
    if config.gaussian_mean == "likelihood":
        return nll
    return nll + data_loss(pred, y, config.loss, weights)


def _losses(
    model: torch.nn.Module,
    x: torch.Tensor,
    y: torch.Tensor,
    targets: PhysicsTargets | None,
    gain: float,
    config: TrainConfig,
    weights: torch.Tensor | None = None,
    selecting: bool = False,
) -> tuple[torch.Tensor, torch.Tensor | None, torch.Tensor]:
    """Data loss, physics loss (on the mean; None without physics) and the mean predictions, in
    loss units; `selecting` (validation): a `data_loss` Gaussian's point loss alone, so its epoch
    and learning rate are chosen as a point model's are."""
    mean, chol = forecast(model(x), gain)
    pred = mean[:, : y.shape[1]]  # a longer model scored at y's horizon
    chol = None if chol is None else chol[:, : y.shape[1]]
    physics = None if targets is None else physics_loss(pred, targets)
    if chol is None or (selecting and config.gaussian_mean == "data_loss"):
        return data_loss(pred, y, config.loss, weights), physics, pred
    return gaussian_loss(pred, chol, y, config, weights), physics, pred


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
        fitted, physics, _ = _losses(model, x, y, targets, gain, config, fit.weights)
        optimizer.zero_grad(set_to_none=True)
        _objective(fitted, physics, fit.spec.lam).backward()
        if config.grad_clip_norm > 0:
            torch.nn.utils.clip_grad_norm_(model.parameters(), config.grad_clip_norm)
        optimizer.step()
        data_sum = data_sum + fitted.detach() * len(x)  # summed on-device: no sync per batch
        if physics is not None:
            physics_sum = physics_sum + physics.detach() * len(x)
    return data_sum.item() / len(order), physics_sum.item() / len(order)


def _objective(fitted: torch.Tensor, physics: torch.Tensor | None, lam: float) -> torch.Tensor:
    """L = L_data + λ L_phy (just L_data without physics)."""
    return fitted if physics is None else fitted + lam * physics


@torch.no_grad()
def validate(model: torch.nn.Module, split: RunSplit, fit: Fit) -> tuple[float, float]:
    """Validation loss (the training objective; see `_losses` for a Gaussian) and ADE in metres."""
    model.eval()
    loss_sum, ade_sum = 0.0, 0.0
    for x, y, state, targets in batches(
        split, torch.arange(len(split.rows)), 1024, fit.encoding, fit.config.device
    ):
        losses = _losses(model, x, y, targets, fit.encoding.gain, fit.config, fit.weights, True)
        fitted, physics, pred = losses
        loss_sum += _objective(fitted, physics, fit.spec.lam).item() * len(x)
        ade_sum += _ade_m(pred.cpu().numpy(), y.cpu().numpy(), state.numpy(), fit.encoding).sum()
    return loss_sum / len(split.rows), ade_sum / len(split.rows)


def _ade_m(
    pred: np.ndarray, truth: np.ndarray, state: np.ndarray, encoding: Encoding
) -> np.ndarray:
    """Per-window mean haversine distance (m) between predictions and targets in loss units."""
    p, t = encoding.to_latlon(pred, state), encoding.to_latlon(truth, state)
    return haversine_m(p[..., 0], p[..., 1], t[..., 0], t[..., 1]).mean(axis=1)


def _fit(
    model: torch.nn.Module, train: RunSplit, validation: RunSplit, fit: Fit
) -> tuple[list[dict], int]:
    """Epochs until early stopping; the best weights are loaded back. Returns the history."""
    spec, config = fit.spec, fit.config
    optimizer = torch.optim.Adam(model.parameters(), lr=config.learning_rate)
    plateau = torch.optim.lr_scheduler.ReduceLROnPlateau(
        optimizer, factor=config.lr_factor, patience=config.lr_patience
    )
    generator = torch.Generator().manual_seed(spec.seed)
    history, best, best_state, waited = [], (float("inf"), 0), None, 0
    for epoch in range(1, config.epochs + 1):
        started = time.perf_counter()
        fitted, physics = _train_epoch(model, optimizer, train, fit, generator)
        val_loss, val_ade = validate(model, validation, fit)
        lr = optimizer.param_groups[0]["lr"]
        plateau.step(val_loss)
        history.append(
            {
                "epoch": epoch,
                "train_data_loss": fitted,
                "train_physics_loss": physics,
                "val_loss": val_loss,
                "val_ade_m": val_ade,
                "lr": lr,
                "seconds": time.perf_counter() - started,
            }
        )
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
    return history, best[1]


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
    train = load_split(windows, "train", spec, config.max_train_windows, fit.encoding)
    validation = load_split(windows, "validation", spec, config.validation_limit(), fit.encoding)
    test = load_split(windows, "test", spec, None, fit.encoding)
    outputs = outputs_per_step(config.output)
    detached = config.gaussian_mean == "data_loss"  # the likelihood moves only the covariance
    model = new_model(spec, fit.encoding, outputs, detached).to(config.device)
    history, best_epoch = _fit(model, train, validation, fit)
    regions, predictions = forecast_run(
        model, validation, test, fit.encoding, config.device, spec.horizon
    )
    out_dir = Path(out_dir)
    with atomic.replacing(out_dir, folder=True) as staging:
        torch.save(model.state_dict(), staging / "model.pt")
        pl.DataFrame(history).write_parquet(staging / "history.parquet")
        predictions.write_parquet(staging / "predictions.parquet")
        regions.write(staging)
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
