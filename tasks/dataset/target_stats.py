"""Standardisation of the relative targets, fitted on training windows only and saved with them."""

import json
from concurrent.futures import ThreadPoolExecutor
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

STATS_SAMPLE = 100_000  # training windows per horizon the statistics are taken from, at most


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


def _sample(starts: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    if len(starts) <= STATS_SAMPLE:
        return starts
    return np.sort(rng.choice(starts, size=STATS_SAMPLE, replace=False))


def _positive(values: np.ndarray) -> list[float]:
    return [float(v) if v > 0 else 1.0 for v in values]


def fit_target_stats(
    train_raw: np.ndarray, starts: dict[int, np.ndarray], input_steps: int, step_s: float
) -> TargetStats:
    """From training windows (`starts`: first rows per horizon) of the training split only; the
    input statistics and the target scales are computed side by side (numpy frees the GIL)."""
    rng = np.random.default_rng(0)
    picked = {h: _sample(s, rng) for h, s in sorted(starts.items())}
    shortest = picked[min(picked)] if picked else np.zeros(0, dtype=np.int64)
    if len(shortest) == 0:
        raise ValueError("no training windows to compute the target statistics from")
    raw_in = train_raw[shortest[:, None] + np.arange(input_steps)]
    with ThreadPoolExecutor(max_workers=2) as pool:
        inputs = pool.submit(_input_stats, raw_in)
        scales = pool.submit(_target_scales, train_raw, picked, input_steps, step_s)
        features, mean, std = inputs.result()
        output_scales = scales.result()
    step = np.sqrt(np.mean((train_raw[:, SOG] * step_s) ** 2))
    return TargetStats(
        input_steps,
        step_s,
        features,
        mean,
        std,
        output_scales,
        _positive(np.array([step]))[0],
        len(shortest),
    )


def _input_stats(raw_in: np.ndarray) -> tuple[dict, dict, dict]:
    """Feature names, mean and std per frame of the relative inputs of windows (B, W_in, 6)."""
    north_east = local_m(raw_in, raw_in[:, -1])  # (B, W_in, 2), shared by both frames
    features, mean, std = {}, {}, {}
    for frame in FRAMES:
        flat = relative_inputs(raw_in, frame, north_east).reshape(-1, len(all_features(frame)))
        features[frame] = list(all_features(frame))
        mean[frame], std[frame] = [float(v) for v in flat.mean(axis=0)], _positive(flat.std(0))
    return features, mean, std


def _target_scales(
    train_raw: np.ndarray, picked: dict[int, np.ndarray], input_steps: int, step_s: float
) -> dict[str, float]:
    """The RMS (m) of each target at each horizon, over that horizon's sampled windows."""
    scales = {}
    for h, rows in picked.items():
        raw = train_raw[rows[:, None] + np.arange(input_steps + h)]
        offset = target_m("offset", raw, input_steps, step_s)
        targets = {"offset": offset, "residual": residual_m(offset, raw, input_steps, step_s)}
        for target, metres in targets.items():
            scales[f"{target}-h{h}"] = _positive(np.array([np.sqrt(np.mean(metres**2))]))[0]
    return scales


def save_target_stats(stats: TargetStats, folder: Path) -> Path:
    """Write `target_stats.json` atomically."""
    target = Path(folder) / TARGET_STATS_FILE
    return atomic.write_text(target, json.dumps(asdict(stats), indent=1))


def load_target_stats(folder: Path) -> TargetStats:
    """Read the target statistics saved next to the scaler."""
    data = json.loads((Path(folder) / TARGET_STATS_FILE).read_text())
    data["output_scale_m"] = {k: float(v) for k, v in data["output_scale_m"].items()}
    return TargetStats(**data)
