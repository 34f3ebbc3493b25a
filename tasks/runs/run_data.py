"""What one run trains on: its target encoding, its windows of a split, and batches of them."""

from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import torch

from models.physics import PhysicsTargets
from tasks.dataset.encoding import Encoding
from tasks.dataset.facts import load_prepared
from tasks.dataset.files import TARGET_STATS_FILE
from tasks.dataset.scaling import load_scaler
from tasks.dataset.target_stats import load_target_stats
from tasks.dataset.traffic_prior import TrafficPrior, load_prior
from tasks.dataset.window_dataset import WindowDataset
from tasks.runs.spec import PreparedWindows, RunSpec

CACHE_BYTES = 1 << 30  # a split's relative inputs and targets are encoded once when they fit


@dataclass
class RunSplit:
    data: WindowDataset
    rows: np.ndarray
    targets: PhysicsTargets | None
    encoded: tuple[torch.Tensor, torch.Tensor, torch.Tensor] | None = None  # x, y, state
    physics: tuple[int, str, str] | None = None  # order, earth, kinematics: targets per batch


def _encode_once(
    data: WindowDataset, rows: np.ndarray, encoding: Encoding, draws: int | None
) -> tuple | None:
    """x, y and state of every row of a relative-target split, if they fit in CACHE_BYTES and
    the run draws at least as many windows as there are (`draws`; None: it reads them all)."""
    per_window = 4 * (data.input_steps * encoding.features + 2 * data.horizon) + 8 * 6
    if encoding.target == "absolute" or len(rows) * per_window > CACHE_BYTES:
        return None  # absolute: gathered from the scaled arrays, as cheap as a copy
    if draws is not None and len(rows) > draws:
        return None  # a pool larger than the epochs draw: encoded batch by batch as drawn
    parts = [data.batch(rows[i : i + 4096], encoding) for i in range(0, len(rows), 4096)]
    return tuple(torch.cat(column) for column in zip(*parts, strict=True))


def encoding_for(windows: PreparedWindows, spec: RunSpec) -> Encoding:
    """The target encoding of a run on a prepared data version."""
    folder = Path(windows.folder)
    stats = None
    if spec.target != "absolute":
        if not (folder / TARGET_STATS_FILE).exists():
            raise ValueError(
                f"{folder}: no {TARGET_STATS_FILE} (prepared by an older version): "
                "run `vessel-pinn prepare` again"
            )
        stats = load_target_stats(folder)
    scaler = load_scaler(folder)
    return Encoding(
        spec.target,
        spec.model_horizon,  # a shorter horizon's run is scored in its model's units
        windows.input_steps,
        windows.step_s,
        scaler,
        stats,
        spec.frame,
        spec.step_inputs,
        spec.position_inputs,
        spec.context,
        *(_priors(folder) if spec.context != "none" else (None, ())),
    )


def _priors(folder: Path) -> tuple[TrafficPrior, tuple[TrafficPrior, ...]]:
    """The traffic prior a `lanes` run reads, its data version's, and the prior without each
    fold of training vessels (what that fold's training windows read)."""
    config = load_prepared(folder).prior()
    priors = [load_prior(folder, config, fold) for fold in (None, *range(config.folds))]
    if any(prior is None for prior in priors):
        raise ValueError(
            f"{folder}: no traffic prior or not one per fold (prepared by an older version): "
            "run `vessel-pinn prepare` again to train with the lanes context"
        )
    return priors[0], tuple(priors[1:])


def load_split(
    windows: PreparedWindows,
    split: str,
    spec: RunSpec,
    limit: int | None,
    encoding: Encoding,
    draws: int | None = None,
) -> RunSplit:
    """A split's windows (a seeded sample of `limit`), encoded once unless the run draws fewer
    (`draws`: epochs × epoch_windows), with their physics targets."""
    data = WindowDataset(Path(windows.folder), split, spec.horizon, windows.input_steps)
    if len(data) == 0:
        raise ValueError(
            f"no {split} windows of horizon {spec.horizon} in {windows.folder}: "
            "is the horizon in windows.horizons, and are the segments long enough?"
        )
    rows = np.arange(len(data))
    if limit is not None and len(rows) > limit:
        rows = np.sort(np.random.default_rng(spec.seed).choice(rows, size=limit, replace=False))
    encoded = _encode_once(data, rows, encoding, draws)
    physics = (spec.physics_order, spec.earth, spec.kinematics) if spec.physics_order else None
    if physics is None or (encoded is None and draws is not None and len(rows) > draws):
        return RunSplit(data, rows, None, encoded, physics)  # targets, if any, per batch
    state = encoded[2] if encoded else data.batch(rows)[2]
    return RunSplit(data, rows, encoding.physics_targets(state, *physics), encoded)


CHUNK_BATCHES = 64  # gather this many batches at once: fewer, larger copies than per batch


def batches(
    split: RunSplit, positions: torch.Tensor, batch_size: int, encoding: Encoding, device: str
) -> Iterator[tuple[torch.Tensor, torch.Tensor, torch.Tensor, PhysicsTargets | None]]:
    """x (B, W_in, F), y (B, H, 2), state (B, 6) and physics targets, in `positions` order."""
    chunk = batch_size * CHUNK_BATCHES
    for first in range(0, len(positions), chunk):
        idx = positions[first : first + chunk]
        if split.encoded is None:
            x, y, state = split.data.batch(split.rows[idx.numpy()], encoding)
        else:
            x, y, state = (column[idx] for column in split.encoded)
        x, y = x.to(device), y.to(device)
        targets = None if split.targets is None else split.targets.select(idx, device)
        if split.targets is None and split.physics is not None:
            targets = encoding.physics_targets(state, *split.physics).select(slice(None), device)
        for start in range(0, len(idx), batch_size):
            end = start + batch_size
            part = None if targets is None else PhysicsTargets(targets.offsets[start:end])
            yield x[start:end], y[start:end], state[start:end], part
