"""Trip points kept between prepares: a trip is interpolated again only when its points change."""

import hashlib
import json
import uuid
from pathlib import Path

import numpy as np
import polars as pl

from tasks import atomic
from tasks.config import InterpolateConfig, SegmentsConfig
from tasks.paths import DataDir
from tasks.repo import digest_code
from tasks.trajectory.interpolate import Tracks, trip_bounds

CACHE_CODE = (
    "tasks.trajectory",
    "tasks.prepare.trip_points",
    "sql/intermediate/trip_points",
    "models.geodesy",
)
INDEX_FILE = "index.parquet"
CHECKED_FILE = "checked.json"  # the parts whose trips passed the fct_trip_points gate
INDEX_SCHEMA = {
    "trip_id": pl.Int64,
    "n_points": pl.Int64,
    "digest": pl.UInt64,
    "outcome": pl.String,
    "part": pl.String,
}
KEPT = "kept"


def cache_dir(data_dir: Path, interpolate: InterpolateConfig, segments: SegmentsConfig) -> Path:
    """The cache of these interpolation and segment settings and this code."""
    settings = {
        "interpolate": interpolate.model_dump(mode="json", exclude={"workers"}),
        "min_duration_h": segments.min_duration_h,
        "code": digest_code(*CACHE_CODE),
    }
    key = hashlib.sha256(json.dumps(settings, sort_keys=True).encode()).hexdigest()[:16]
    return DataDir(data_dir).trip_cache(key)


def read_index(folder: Path) -> pl.DataFrame:
    """Every cached trip: its digest, outcome and the part file holding its points."""
    path = Path(folder) / INDEX_FILE
    if not path.exists():
        return pl.DataFrame(schema=INDEX_SCHEMA)
    return pl.read_parquet(path, glob=False).cast(INDEX_SCHEMA)


def reused_trips(digests: pl.DataFrame, index: pl.DataFrame) -> pl.DataFrame:
    """The index rows of trips whose points are exactly as when they were cached."""
    return index.join(digests, on=["trip_id", "n_points", "digest"], how="semi")


def trip_outcomes(tracks: Tracks, kept: pl.Series) -> pl.DataFrame:
    """`trip_id, outcome` of every trip of `tracks`: kept, too few timestamps or too short."""
    if len(tracks) == 0:
        return pl.DataFrame(schema={"trip_id": pl.Int64, "outcome": pl.String})
    bounds = trip_bounds(tracks.trip_id)
    starts, stops = bounds[:-1], bounds[1:]
    usable = (stops - starts >= 2) & (tracks.t_s[stops - 1] > tracks.t_s[starts])
    ids = tracks.trip_id[starts]
    outcome = np.where(usable, "short_segment", "too_few_timestamps").astype(object)
    outcome[np.isin(ids, kept.to_numpy())] = KEPT
    return pl.DataFrame({"trip_id": ids, "outcome": pl.Series(outcome, dtype=pl.String)})


def new_part_name() -> str:
    """A fresh part file name: parts are written once and never changed."""
    return f"part-{uuid.uuid4().hex}.parquet"


def write_index(folder: Path, index: pl.DataFrame) -> None:
    """Replace the index atomically, then delete the parts it no longer names."""
    with atomic.replacing(Path(folder) / INDEX_FILE) as staged:
        index.write_parquet(staged)
    named = set(index["part"].drop_nulls())
    for part in Path(folder).glob("part-*.parquet"):
        if part.name not in named:
            part.unlink()


def _kept_parts(folder: Path) -> pl.DataFrame:
    return read_index(folder).filter(pl.col("outcome") == KEPT).select("trip_id", "part")


def unchecked_trips(folder: Path) -> list[int] | None:
    """The current trips whose part has not passed the trip-points gate; None when no part of
    them has (every trip is new to it)."""
    path = Path(folder) / CHECKED_FILE
    checked = set(json.loads(path.read_text())) if path.exists() else set()
    kept = _kept_parts(folder)
    if not checked & set(kept["part"]):
        return None
    return kept.filter(~pl.col("part").is_in(sorted(checked)))["trip_id"].to_list()


def mark_checked(folder: Path) -> None:
    """Record the parts the current trips come from as having passed the trip-points gate."""
    parts = sorted(set(_kept_parts(folder)["part"]))
    atomic.write_text(Path(folder) / CHECKED_FILE, json.dumps(parts))


def dropped_counts(index: pl.DataFrame) -> dict[str, int]:
    """Trips in, and trips dropped per reason, from the current trips' index rows."""
    counts = dict(index.group_by("outcome").len().iter_rows())
    return {
        "trips_in": index.height,
        "too_few_timestamps": counts.get("too_few_timestamps", 0),
        "short_segment": counts.get("short_segment", 0),
    }
