"""The split stage: the staged segments get their split, by vessel or by time."""

from pathlib import Path

import polars as pl
from prefect import task

from tasks import atomic
from tasks.config import SplitConfig
from tasks.layout import SEGMENTS_FILE, TRIP_POINTS_FILE, UNSPLIT_SEGMENTS_FILE
from tasks.prepare.split import split_vessels
from tasks.prepare.time_split import split_by_time


def split_segments(
    staging: Path, config: SplitConfig, min_duration_h: float
) -> tuple[pl.DataFrame, dict[str, int]]:
    """Staged segments with `split`, and segments dropped per reason (a time split cuts points)."""
    segments = pl.read_parquet(staging / UNSPLIT_SEGMENTS_FILE)
    if config.kind == "vessel":
        splits = split_vessels(segments.select("mmsi", "ship_type"), config)
        return segments.join(splits, on="mmsi").sort("segment_id"), {}
    points = pl.read_parquet(staging / TRIP_POINTS_FILE)
    points, labelled, dropped = split_by_time(points, segments, config, min_duration_h * 3600.0)
    with atomic.replacing(staging / TRIP_POINTS_FILE) as staged:
        points.write_parquet(staged, compression="zstd")
    return labelled, dropped


@task(task_run_name="split")
def split_task(
    staging: str, config: SplitConfig, min_duration_h: float
) -> tuple[dict[str, int], dict[str, int]]:
    """Write the staged segments with their split; vessels per split, segments dropped."""
    labelled, dropped = split_segments(Path(staging), config, min_duration_h)
    with atomic.replacing(Path(staging) / SEGMENTS_FILE) as staged:
        labelled.write_parquet(staged)
    (Path(staging) / UNSPLIT_SEGMENTS_FILE).unlink()
    counts = labelled.group_by("split").agg(pl.col("mmsi").n_unique())
    return {row["split"]: row["mmsi"] for row in counts.iter_rows(named=True)}, dropped
