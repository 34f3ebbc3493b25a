"""The split stage: the staged segments get their split, by vessel or by time."""

from collections.abc import Collection
from dataclasses import dataclass
from pathlib import Path

import polars as pl

from tasks import atomic
from tasks.config import SplitConfig
from tasks.dataset.files import SEGMENTS_FILE, TRIP_POINTS_FILE, UNSPLIT_SEGMENTS_FILE
from tasks.dataset.months import partial_months
from tasks.lazy_task import task
from tasks.prepare.split.by_time import split_by_time
from tasks.prepare.split.by_vessel import split_vessels
from tasks.sufficiency import require_segments, require_splits


@dataclass(frozen=True)
class SplitOutcome:
    """What the split did: vessels per split, segments dropped per reason, and the months."""

    vessels: dict[str, int]
    dropped: dict[str, int]
    months: dict[str, list[str]] | None  # a time split's months per split (and `left_out`)
    partial: dict[str, float]  # partial months, each with its share of the median month


def split_segments(
    staging: Path, config: SplitConfig, min_duration_h: float, partial: Collection[str] = ()
) -> tuple[pl.DataFrame, dict[str, int], dict[str, list[str]] | None]:
    """Staged segments with `split`, segments dropped per reason (a time split cuts points),
    and a time split's months; a time split never tests on `partial` months."""
    segments = pl.read_parquet(staging / UNSPLIT_SEGMENTS_FILE, glob=False)
    require_segments(segments.height, min_duration_h)
    if config.kind == "vessel":
        splits = split_vessels(segments.select("mmsi", "ship_type"), config)
        return segments.join(splits, on="mmsi").sort("segment_id"), {}, None
    points = pl.read_parquet(staging / TRIP_POINTS_FILE, glob=False)
    points, labelled, dropped, months = split_by_time(
        points, segments, config, min_duration_h * 3600.0, partial
    )
    with atomic.replacing(staging / TRIP_POINTS_FILE) as staged:
        points.write_parquet(staged, compression="zstd")
    return labelled, dropped, months


@task(task_run_name="split")
def split_task(
    staging: str, config: SplitConfig, min_duration_h: float, month_positions: dict[str, int]
) -> SplitOutcome:
    """Write the staged segments with their split (`month_positions`: the archive's reports
    per month, which say which months are partial)."""
    partial = partial_months(month_positions, config.partial_month_fraction)
    labelled, dropped, months = split_segments(Path(staging), config, min_duration_h, partial)
    with atomic.replacing(Path(staging) / SEGMENTS_FILE) as staged:
        labelled.write_parquet(staged)
    (Path(staging) / UNSPLIT_SEGMENTS_FILE).unlink()
    counts = labelled.group_by("split").agg(pl.col("mmsi").n_unique())
    vessels = {row["split"]: row["mmsi"] for row in counts.iter_rows(named=True)}
    require_splits(vessels, config.kind)
    return SplitOutcome(vessels, dropped, months, partial)
