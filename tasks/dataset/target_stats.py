"""Standardisation of the relative targets, from sums over every training window; saved."""

import json
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from tasks import atomic
from tasks.dataset.files import TARGET_STATS_FILE
from tasks.dataset.relative import (
    FRAMES,
    SOG,
    all_features,
    local_m,
    relative_inputs,
    residual_m,
    target_m,
)

TARGETS = ("offset", "residual")
CHUNK_WINDOWS = 20_000  # windows summed at once (each holds W_in × 15 float64 per frame)


@dataclass(frozen=True)
class TargetStats:
    """Input mean/std per frame, RMS of each target, and the one scale losses are divided by."""

    input_steps: int
    step_s: float
    features: dict[str, list[str]]  # frame → every input feature (tasks.relative.all_features)
    mean: dict[str, list[float]]
    std: dict[str, list[float]]
    output_scale_m: dict[str, float]  # "offset-h15" → RMS of that target (m)
    loss_scale_m: float  # RMS distance moved in one step on the training split (m)
    windows: int  # training windows the input statistics are taken from


def _positive(values: np.ndarray) -> list[float]:
    return [float(v) if v > 0 else 1.0 for v in values]


def _over_steps(values: np.ndarray) -> np.ndarray:
    """The sum over axis 1 of (B, T, …), added step by step: one order whatever B is."""
    total = values[:, 0].copy()
    for k in range(1, values.shape[1]):
        total += values[:, k]
    return total


def input_sums(raw: np.ndarray, starts: np.ndarray, input_steps: int) -> dict[str, np.ndarray]:
    """Per window (B, F): the sum and the sum of squares over its input steps of every relative
    input feature, per frame (`sum-<frame>`, `square-<frame>`)."""
    raw_in = raw[starts.astype(np.int64)[:, None] + np.arange(input_steps)]  # (B, W_in, 6)
    north_east = local_m(raw_in, raw_in[:, -1])  # (B, W_in, 2), shared by both frames
    sums = {}
    for frame in FRAMES:
        values = relative_inputs(raw_in, frame, north_east)  # (B, W_in, F)
        sums[f"sum-{frame}"], sums[f"square-{frame}"] = _over_steps(values), _over_steps(values**2)
    return sums


def target_sums(
    raw: np.ndarray, starts: np.ndarray, input_steps: int, horizon: int, step_s: float
) -> dict[str, np.ndarray]:
    """Per window (B,): the sum of squared metres of each target (`offset`, `residual`)."""
    rows = starts.astype(np.int64)[:, None] + np.arange(input_steps + horizon)
    window = raw[rows]  # (B, W_in + H, 6)
    offset = target_m("offset", window, input_steps, step_s)  # (B, H, 2)
    residual = residual_m(offset, window, input_steps, step_s)
    squares = {"offset": offset**2, "residual": residual**2}
    return {name: _over_steps(v.reshape(len(v), -1)) for name, v in squares.items()}


def stats_from_sums(
    inputs: dict[str, np.ndarray],
    targets: dict[int, dict[str, float]],
    windows: dict[int, int],
    train_raw: np.ndarray,
    input_steps: int,
    step_s: float,
) -> TargetStats:
    """The statistics from sums over every training window: `inputs` as `input_sums` totals
    over the shortest horizon's windows, `targets[h]` as `target_sums` totals, `windows[h]`."""
    shortest = min(windows) if windows else None
    if shortest is None or windows[shortest] == 0:
        raise ValueError("no training windows to compute the target statistics from")
    values = windows[shortest] * input_steps
    features, mean, std = {}, {}, {}
    for frame in FRAMES:
        average = inputs[f"sum-{frame}"] / values
        spread = np.sqrt(np.maximum(inputs[f"square-{frame}"] / values - average**2, 0.0))
        features[frame] = list(all_features(frame))
        mean[frame], std[frame] = [float(v) for v in average], _positive(spread)
    scales = {
        f"{target}-h{h}": _positive(np.array([np.sqrt(sums[target] / (windows[h] * h * 2))]))[0]
        for h, sums in targets.items()
        for target in TARGETS
    }
    step = np.sqrt(np.mean((train_raw[:, SOG] * step_s) ** 2))
    return TargetStats(
        input_steps,
        step_s,
        features,
        mean,
        std,
        scales,
        _positive(np.array([step]))[0],
        windows[shortest],
    )


def fit_target_stats(
    train_raw: np.ndarray, starts: dict[int, np.ndarray], input_steps: int, step_s: float
) -> TargetStats:
    """From every training window (`starts`: first rows per horizon) of the training split."""
    shortest = min(starts) if starts else None
    inputs: dict[str, np.ndarray] = {}
    for begin in range(0, len(starts[shortest]) if starts else 0, CHUNK_WINDOWS):
        chunk = input_sums(train_raw, starts[shortest][begin : begin + CHUNK_WINDOWS], input_steps)
        inputs = {k: inputs.get(k, 0.0) + v.sum(0) for k, v in chunk.items()}
    targets = {}
    for h, rows in starts.items():
        sums = [
            target_sums(train_raw, rows[b : b + CHUNK_WINDOWS], input_steps, h, step_s)
            for b in range(0, len(rows), CHUNK_WINDOWS)
        ]
        targets[h] = {t: float(sum(part[t].sum() for part in sums)) for t in TARGETS}
    windows = {h: len(rows) for h, rows in starts.items()}
    return stats_from_sums(inputs, targets, windows, train_raw, input_steps, step_s)


def save_target_stats(stats: TargetStats, folder: Path) -> Path:
    """Write `target_stats.json` atomically."""
    target = Path(folder) / TARGET_STATS_FILE
    return atomic.write_text(target, json.dumps(asdict(stats), indent=1))


def load_target_stats(folder: Path) -> TargetStats:
    """Read the target statistics saved next to the scaler."""
    data = json.loads((Path(folder) / TARGET_STATS_FILE).read_text())
    data["output_scale_m"] = {k: float(v) for k, v in data["output_scale_m"].items()}
    return TargetStats(**data)
