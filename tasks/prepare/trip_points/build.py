"""The trip-points stage: int_trips → 2-minute grid → features → segments of at least 3 hours."""

import numpy as np
import polars as pl

from tasks.config import InterpolateConfig, SegmentsConfig
from tasks.trajectory.interpolate import Tracks, interpolate_parallel, trip_bounds
from tasks.trajectory.kinematics import add_features


def keep_long_segments(points: dict[str, np.ndarray], min_duration_s: float) -> dict:
    """Only the trips whose feature points span at least `min_duration_s`."""
    if len(points["trip_id"]) == 0:
        return points
    bounds = trip_bounds(points["trip_id"])
    starts, stops = bounds[:-1], bounds[1:]
    t = points["t_s"]
    long_enough = t[stops - 1] - t[starts] >= min_duration_s - 1e-6
    keep = np.repeat(long_enough, stops - starts)
    return {k: v[keep] for k, v in points.items()}


def count_trips(trip_id: np.ndarray) -> int:
    """How many trips a sorted id array holds."""
    return len(trip_bounds(trip_id)) - 1 if len(trip_id) else 0


def build_trip_points(
    tracks: Tracks, trips: pl.DataFrame, interpolate: InterpolateConfig, segments: SegmentsConfig
) -> tuple[pl.DataFrame, dict[str, int]]:
    """The fct_trip_points rows and the number of trips dropped per reason."""
    grid, too_few = interpolate_parallel(
        tracks, interpolate.step_s, interpolate.interpolation, interpolate.workers
    )
    points = keep_long_segments(add_features(grid), segments.min_duration_h * 3600.0)
    short = count_trips(grid.trip_id) - count_trips(points["trip_id"])
    frame = (
        pl.DataFrame(points)
        .rename({"trip_id": "segment_id"})
        .with_columns(pl.from_epoch((pl.col("t_s") * 1e6).round().cast(pl.Int64), "us").alias("ts"))
        .join(trips.rename({"trip_id": "segment_id"}), on="segment_id", how="left")
        .select(
            "segment_id",
            "mmsi",
            "ts",
            "lat",
            "lon",
            "sog_mps",
            "cog_deg",
            "accel_mps2",
            "cog_rate_dps",
            "kinematics_derived",
        )
    )
    return frame, {"too_few_timestamps": too_few, "short_segment": short}


def summarise_segments(points: pl.DataFrame, vessels: pl.DataFrame) -> pl.DataFrame:
    """One row per segment: vessel, ship type, time span and point count (split comes later)."""
    return (
        points.group_by("segment_id", maintain_order=True)
        .agg(
            pl.col("mmsi").first(),
            pl.col("ts").min().alias("start_ts"),
            pl.col("ts").max().alias("end_ts"),
            pl.len().alias("points"),
        )
        .join(vessels, on="mmsi", how="left")
        .select("segment_id", "mmsi", "ship_type", "start_ts", "end_ts", "points")
        .sort("segment_id")
    )
