"""Rule 14: stride-1 sliding windows per segment, as an index over one array per split."""

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import polars as pl
from prefect import task

from tasks import progress
from tasks.config import WindowsConfig
from tasks.layout import SEGMENTS_FILE, TRIP_POINTS_FILE, WINDOWS_FILE, raw_file, scaled_file
from tasks.prepare.kinematics import FEATURES
from tasks.prepare.scaling import MinMaxScaler, fit_scaler, save_scaler
from tasks.prepare.split import SPLITS
from tasks.prepare.target_stats import TargetStats, fit_target_stats, save_target_stats


@dataclass(frozen=True)
class SplitArrays:
    """One split's points, segment after segment: raw features (n, F) and segment extents."""

    raw: np.ndarray
    segment_id: np.ndarray
    offset: np.ndarray
    length: np.ndarray


def split_arrays(points: pl.DataFrame, segments: pl.DataFrame) -> dict[str, SplitArrays]:
    """Contiguous raw feature arrays per split, segments in id order, points in time order."""
    joined = points.join(segments.select("segment_id", "split"), on="segment_id").sort(
        "segment_id", "ts"
    )
    out = {}
    for split in SPLITS:
        part = joined.filter(pl.col("split") == split)
        ids, lengths = np.unique(part["segment_id"].to_numpy(), return_counts=True)
        offsets = np.concatenate(([0], np.cumsum(lengths)[:-1])).astype(np.int64)
        raw = part.select(FEATURES).to_numpy().astype(np.float64)
        out[split] = SplitArrays(raw, ids, offsets, lengths.astype(np.int64))
    return out


def window_index(arrays: SplitArrays, input_steps: int, horizon: int) -> pl.DataFrame:
    """`segment_id, start_idx, case2_position` of every window; `points − W_in − H + 1` each."""
    counts = np.maximum(arrays.length - input_steps - horizon + 1, 0)
    segment = np.repeat(np.arange(len(counts)), counts)
    first = np.concatenate(([0], np.cumsum(counts)[:-1]))
    within = np.arange(int(counts.sum())) - np.repeat(first, counts)
    last = counts[segment] - 1
    position = np.full(len(within), None, dtype=object)
    position[within == (last // 2)] = "middle"
    position[within == last] = "end"
    position[within == 0] = "begin"
    return pl.DataFrame(
        {
            "segment_id": arrays.segment_id[segment],
            "start_idx": arrays.offset[segment] + within,
            "case2_position": pl.Series(position, dtype=pl.String),
        }
    )


def build_windows(
    arrays: dict[str, SplitArrays], config: WindowsConfig, step_s: float
) -> tuple[MinMaxScaler, TargetStats, pl.DataFrame]:
    """Fit the scaler and the target statistics on train; index every window of every split."""
    scaler = fit_scaler(arrays["train"].raw)
    parts = [
        window_index(arrays[split], config.input_steps, horizon).with_columns(
            pl.lit(split).alias("split"), pl.lit(horizon).alias("horizon_steps")
        )
        for horizon in config.horizons
        for split in SPLITS
    ]
    index = pl.concat(parts).with_row_index("window_id").cast({"window_id": pl.Int64})
    columns = ["window_id", "segment_id", "split", "horizon_steps", "start_idx", "case2_position"]
    train = index.filter(pl.col("split") == "train")
    starts = {
        h: train.filter(pl.col("horizon_steps") == h)["start_idx"].to_numpy()
        for h in config.horizons
    }
    stats = fit_target_stats(arrays["train"].raw, starts, config.input_steps, step_s)
    return scaler, stats, index.select(columns)


def save_windows(
    folder: Path,
    arrays: dict[str, SplitArrays],
    scaler: MinMaxScaler,
    stats: TargetStats,
    index: pl.DataFrame,
) -> None:
    """Write raw and scaled arrays per split, the scaler, target statistics and window index."""
    for split, part in arrays.items():
        np.save(folder / raw_file(split), part.raw)
        np.save(folder / scaled_file(split), scaler.scale(part.raw))
    save_scaler(scaler, folder)
    save_target_stats(stats, folder)
    index.write_parquet(folder / WINDOWS_FILE)


@task(task_run_name="windows")
def windows_task(staging: str, config: WindowsConfig, step_s: float) -> dict[str, int]:
    """Split arrays, scaler and window index from staged trip points; windows per split."""
    folder = Path(staging)
    progress.report("prepare: scaling and windows")
    points = pl.read_parquet(folder / TRIP_POINTS_FILE)
    segments = pl.read_parquet(folder / SEGMENTS_FILE)
    arrays = split_arrays(points, segments)
    scaler, stats, index = build_windows(arrays, config, step_s)
    save_windows(folder, arrays, scaler, stats, index)
    counts = index.group_by("split").len()
    return {row["split"]: row["len"] for row in counts.iter_rows(named=True)}
