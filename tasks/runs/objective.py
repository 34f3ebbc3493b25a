"""What a run is judged by while it trains and when it is scored: its losses and validation ADE."""

import os
from dataclasses import dataclass

import numpy as np
import torch

from models.gaussian import forecast, nll_per_step
from models.geodesy import haversine_m
from models.physics import PhysicsTargets, physics_loss
from tasks.config import TrainConfig
from tasks.dataset.encoding import Encoding
from tasks.runs.run_data import RunSplit, batches
from tasks.runs.spec import RunSpec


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


def losses(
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


def objective(fitted: torch.Tensor, physics: torch.Tensor | None, lam: float) -> torch.Tensor:
    """L = L_data + λ L_phy (just L_data without physics)."""
    return fitted if physics is None else fitted + lam * physics


@torch.no_grad()
def validate(model: torch.nn.Module, split: RunSplit, fit: Fit) -> tuple[float, float]:
    """Validation loss (the training objective; see `losses` for a Gaussian) and ADE in metres."""
    model.eval()
    loss_sum, ade_sum = 0.0, 0.0
    for x, y, state, targets in batches(
        split, torch.arange(len(split.rows)), 1024, fit.encoding, fit.config.device
    ):
        scored = losses(model, x, y, targets, fit.encoding.gain, fit.config, fit.weights, True)
        fitted, physics, pred = scored
        loss_sum += objective(fitted, physics, fit.spec.lam).item() * len(x)
        ade_sum += ade_m(pred.cpu().numpy(), y.cpu().numpy(), state.numpy(), fit.encoding).sum()
    return loss_sum / len(split.rows), ade_sum / len(split.rows)


def ade_m(pred: np.ndarray, truth: np.ndarray, state: np.ndarray, encoding: Encoding) -> np.ndarray:
    """Per-window mean haversine distance (m) between predictions and targets in loss units."""
    p, t = encoding.to_latlon(pred, state), encoding.to_latlon(truth, state)
    return haversine_m(p[..., 0], p[..., 1], t[..., 0], t[..., 1]).mean(axis=1)
