"""Rule 14: stride-1 sliding windows per segment, as an index over one array per split."""

from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import polars as pl

from tasks import progress
from tasks.config import WindowsConfig
from tasks.dataset.files import SEGMENTS_FILE, TRIP_POINTS_FILE, WINDOWS_FILE, raw_file, scaled_file
from tasks.dataset.scaling import MinMaxScaler, fit_scaler, save_scaler
from tasks.dataset.target_stats import TARGETS, TargetStats, save_target_stats, stats_from_sums
from tasks.lazy_task import task
from tasks.paths import DataDir
from tasks.prepare.split.by_vessel import SPLITS
from tasks.prepare.window_facts import (
    INPUT_COLUMNS,
    facts_key,
    known_facts,
    segment_digests,
    segment_facts,
    window_counts,
)
from tasks.trajectory.interpolate import trip_bounds
from tasks.trajectory.kinematics import FEATURES
from tasks.trajectory.manoeuvres import MANOEUVRES, manoeuvres


@dataclass(frozen=True)
class SplitArrays:
    """One split's points, segment after segment: raw features (n, F) and segment extents."""

    raw: np.ndarray
    segment_id: np.ndarray
    offset: np.ndarray
    length: np.ndarray
    start_us: np.ndarray | None = None  # each segment's first time (µs), which its digest holds


def split_arrays(points: pl.DataFrame, segments: pl.DataFrame) -> dict[str, SplitArrays]:
    """Contiguous raw feature arrays per split, segments in id order, points in time order (the
    staged trip points are in that order already; other frames are sorted first)."""
    segment, t = points["segment_id"].to_numpy(), points["ts"].to_physical().to_numpy()
    if not _in_segment_time_order(segment, t):
        points = points.sort("segment_id", "ts")
        segment = points["segment_id"].to_numpy()
    features = points.select(FEATURES).to_numpy().astype(np.float64, copy=False)
    times = points["ts"].dt.cast_time_unit("us").to_physical().to_numpy()
    split = _split_codes(segment, segments)
    out = {}
    for code, name in enumerate(SPLITS):
        rows = np.flatnonzero(split == code)
        ids, offsets, lengths = _runs(segment[rows])
        out[name] = SplitArrays(features[rows], ids, offsets, lengths, times[rows][offsets])
    return out


def _in_segment_time_order(segment: np.ndarray, t: np.ndarray) -> bool:
    step = np.diff(segment)
    return bool(np.all((step > 0) | ((step == 0) & (np.diff(t) > 0))))


def _split_codes(segment: np.ndarray, segments: pl.DataFrame) -> np.ndarray:
    """Each point's split as its index in SPLITS; -1 for a segment `segments` does not keep."""
    table = segments.select("segment_id", "split").sort("segment_id")
    ids = table["segment_id"].to_numpy()
    codes = table["split"].replace_strict(list(SPLITS), list(range(len(SPLITS)))).to_numpy()
    if len(ids) == 0:
        return np.full(len(segment), -1)
    at = np.minimum(np.searchsorted(ids, segment), len(ids) - 1)
    return np.where(ids[at] == segment, codes[at], -1)


def _runs(segment: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The ids, first rows and lengths of the runs of a sorted id array (int64)."""
    if len(segment) == 0:
        none = np.zeros(0, dtype=np.int64)
        return segment[:0], none, none
    bounds = trip_bounds(segment)
    return segment[bounds[:-1]], bounds[:-1], np.diff(bounds)


def window_index(
    arrays: SplitArrays, input_steps: int, horizon: int, kinds: np.ndarray | None = None
) -> pl.DataFrame:
    """`segment_id, start_idx, manoeuvre, case2_position` of every window; `points − W_in − H +
    1` each. The manoeuvre is what the window's observed future does (for skill by stratum):
    `kinds` (codes into MANOEUVRES, window after window) where known, else computed here."""
    counts = window_counts(arrays.length, input_steps, horizon)
    segment = np.repeat(np.arange(len(counts)), counts)
    first = np.cumsum(counts) - counts  # each segment's first window (an empty split: none)
    within = np.arange(int(counts.sum())) - np.repeat(first, counts)
    last = counts[segment] - 1
    within_s, last_s = pl.Series(within), pl.Series(last)
    position = (
        pl.when(within_s == 0)
        .then(pl.lit("begin"))
        .when(within_s == last_s)
        .then(pl.lit("end"))
        .when(within_s == last_s // 2)
        .then(pl.lit("middle"))
    )
    starts = arrays.offset[segment] + within
    if kinds is None:
        kinds = manoeuvres(arrays.raw, starts, input_steps, horizon)
    names = pl.Series(kinds, dtype=pl.Int8).replace_strict(
        list(range(len(MANOEUVRES))), list(MANOEUVRES), return_dtype=pl.String
    )
    return pl.DataFrame(
        {"segment_id": arrays.segment_id[segment], "start_idx": starts, "manoeuvre": names}
    ).with_columns(position.cast(pl.String).alias("case2_position"))


def split_facts(
    arrays: dict[str, SplitArrays], config: WindowsConfig, step_s: float, cache: Path | None
) -> dict[str, pl.DataFrame]:
    """Each split's `window_facts.segment_facts`, segment after segment, with sums for the
    training split; those `cache` (a folder, or none) lacks are computed and kept there."""
    sizes = [len(arrays[split].offset) for split in SPLITS]

    def digests(a: SplitArrays) -> np.ndarray:
        start = a.start_us if a.start_us is not None else np.zeros(len(a.offset), np.int64)
        return segment_digests(a.raw, a.offset, a.length, start)

    def compute(missing: np.ndarray) -> pl.DataFrame:
        parts, masks = [], np.split(missing, np.cumsum(sizes)[:-1])
        for split, mask in zip(SPLITS, masks, strict=True):
            a, summed = arrays[split], split == "train"
            parts.append(
                segment_facts(a.raw, a.offset[mask], a.length[mask], config, step_s, summed)
            )
        return pl.concat(parts)

    every = np.concatenate([digests(arrays[split]) for split in SPLITS])
    train = np.repeat([split == "train" for split in SPLITS], sizes)
    table = known_facts(cache, every, train, compute)
    begins = np.cumsum(sizes) - sizes
    return {s: table.slice(b, n) for s, b, n in zip(SPLITS, begins, sizes, strict=True)}


def _kinds(facts: pl.DataFrame, horizon: int) -> np.ndarray:
    return facts[f"manoeuvres-h{horizon}"].to_arrow().flatten().to_numpy()


def stats_from_facts(
    train: SplitArrays, facts: pl.DataFrame, config: WindowsConfig, step_s: float
) -> TargetStats:
    """The target statistics from the training segments' sums."""
    inputs = {name: facts[name].to_numpy().sum(axis=0) for name in INPUT_COLUMNS}
    targets = {
        h: {t: float(facts[f"{t}-h{h}"].to_numpy().sum()) for t in TARGETS} for h in config.horizons
    }
    windows = {
        h: int(window_counts(train.length, config.input_steps, h).sum()) for h in config.horizons
    }
    return stats_from_sums(inputs, targets, windows, train.raw, config.input_steps, step_s)


def build_windows(
    arrays: dict[str, SplitArrays],
    config: WindowsConfig,
    step_s: float,
    cache: Path | None = None,
) -> tuple[MinMaxScaler, TargetStats, pl.DataFrame]:
    """Fit the scaler and the target statistics on train; index every window of every split
    (the segments' facts kept in `cache` between prepares, when given)."""
    scaler = fit_scaler(arrays["train"].raw)
    facts = split_facts(arrays, config, step_s, cache)
    parts = [
        window_index(
            arrays[split], config.input_steps, horizon, _kinds(facts[split], horizon)
        ).with_columns(pl.lit(split).alias("split"), pl.lit(horizon).alias("horizon_steps"))
        for horizon in config.horizons
        for split in SPLITS
    ]
    index = pl.concat(parts).with_row_index("window_id").cast({"window_id": pl.Int64})
    columns = [
        "window_id",
        "segment_id",
        "split",
        "horizon_steps",
        "start_idx",
        "case2_position",
        "manoeuvre",
    ]
    stats = stats_from_facts(arrays["train"], facts["train"], config, step_s)
    return scaler, stats, index.select(columns)


def save_windows(
    folder: Path,
    arrays: dict[str, SplitArrays],
    scaler: MinMaxScaler,
    stats: TargetStats,
    index: pl.DataFrame,
) -> None:
    """Write raw and scaled arrays per split (two at a time: numpy and the writes free the GIL),
    the scaler, target statistics and window index."""

    def write(job: tuple[str, bool]) -> None:
        split, scaled = job
        raw = arrays[split].raw
        path = folder / (scaled_file(split) if scaled else raw_file(split))
        np.save(path, scaler.scale(raw) if scaled else raw)

    jobs = [(split, scaled) for split in arrays for scaled in (False, True)]
    with ThreadPoolExecutor(max_workers=2) as pool:
        list(pool.map(write, jobs))
    save_scaler(scaler, folder)
    save_target_stats(stats, folder)
    index.write_parquet(folder / WINDOWS_FILE)


@task(task_run_name="windows")
def windows_task(
    data_dir: Path, staging: str, config: WindowsConfig, step_s: float
) -> dict[str, int]:
    """Split arrays, scaler and window index from staged trip points (the segments' facts kept
    in `data_dir`'s cache); windows per split."""
    folder = Path(staging)
    progress.report("prepare: scaling and windows")
    points = pl.read_parquet(folder / TRIP_POINTS_FILE, glob=False)
    segments = pl.read_parquet(folder / SEGMENTS_FILE, glob=False)
    arrays = split_arrays(points, segments)
    cache = DataDir(data_dir).window_facts(facts_key(config, step_s))
    scaler, stats, index = build_windows(arrays, config, step_s, cache)
    save_windows(folder, arrays, scaler, stats, index)
    counts = index.group_by("split").len()
    return {row["split"]: row["len"] for row in counts.iter_rows(named=True)}
