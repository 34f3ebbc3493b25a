"""Vessel buckets: the trips to interpolate, cut by a hash of the MMSI, built bucket by bucket."""

import shutil
from pathlib import Path

import duckdb
import polars as pl

from tasks import atomic, progress, warehouse
from tasks.config import InterpolateConfig, SegmentsConfig, WarehouseConfig
from tasks.dataset.files import TRIP_POINTS_FILE, UNSPLIT_SEGMENTS_FILE
from tasks.lazy_task import task
from tasks.prepare.trip_points import trip_cache
from tasks.prepare.trip_points.build import build_trip_points
from tasks.stage_counts import StageCounts
from tasks.sufficiency import require_trips
from tasks.trajectory.interpolate import Tracks

BUCKETS_DIR = "buckets"  # staging only: the trips to build per bucket, then their trip points
DIGESTS_FILE = "digests.parquet"
TRACK_COLUMNS = ("trip_id", "t_s", "lat", "lon", "sog_kn", "cog_deg")


def export_buckets(
    con: duckdb.DuckDBPyConnection, staging: Path, buckets: int, cache: Path
) -> tuple[list[str], int, int]:
    """Write the trips the cache lacks as one Parquet folder per vessel bucket; the names of the
    folders that hold points, how many trips the cache already has, and the points to build."""
    folder = Path(staging) / BUCKETS_DIR
    folder.mkdir(parents=True, exist_ok=True)
    digests = pl.from_arrow(warehouse.run_query(con, "int_trip_digests", {}))
    digests.write_parquet(folder / DIGESTS_FILE)
    reused = trip_cache.reused_trips(digests, trip_cache.read_index(cache))
    todo = digests.join(reused, on="trip_id", how="anti").select("trip_id", "n_points")
    con.register("trips_to_build", todo.select("trip_id").to_arrow())
    try:
        relation = warehouse.relation(con, "int_trip_buckets", {"buckets": buckets})
        relation.write_parquet(
            str(folder / "tracks"), partition_by=["bucket"], write_partition_columns=False
        )
    finally:
        con.unregister("trips_to_build")
    names = sorted(p.name for p in (folder / "tracks").glob("bucket=*") if any(p.glob("*")))
    return names, reused.height, int(todo["n_points"].sum())


def _files(folder: Path, pattern: str) -> list[str]:
    """The files under `folder` matching `pattern`, sorted: the folder's own name is never a
    glob (a data dir may be called `runs[1]`)."""
    return sorted(str(path) for path in folder.glob(pattern))


def read_bucket(folder: Path) -> tuple[Tracks, pl.DataFrame]:
    """A bucket's tracks sorted by trip and time, and one row of facts per trip."""
    rows = pl.read_parquet(_files(Path(folder), "*.parquet"), hive_partitioning=False, glob=False)
    rows = rows.sort("trip_id", "t_s")
    tracks = Tracks(*(rows[c].to_numpy() for c in TRACK_COLUMNS))
    trips = rows.group_by("trip_id").agg(pl.col("mmsi").first(), pl.col("kinematics_derived").any())
    return tracks, trips


def build_bucket(
    staging: Path, bucket: str, interpolate: InterpolateConfig, segments: SegmentsConfig
) -> int:
    """One bucket's trip points and each trip's outcome, written beside its tracks; trips in."""
    tracks, trips = read_bucket(Path(staging) / BUCKETS_DIR / "tracks" / bucket)
    one_process = interpolate.model_copy(update={"workers": 1})  # the task runner parallelises
    frame, _ = build_trip_points(tracks, trips, one_process, segments)
    out = Path(staging) / BUCKETS_DIR / "points" / bucket
    out.mkdir(parents=True, exist_ok=True)
    frame.write_parquet(out / "points.parquet")
    outcomes = trip_cache.trip_outcomes(tracks, frame["segment_id"].unique())
    outcomes.write_parquet(out / "outcomes.parquet")
    return len(trips)


def _store_new_trips(con: duckdb.DuckDBPyConnection, staging: Path, cache: Path) -> pl.DataFrame:
    """Move this prepare's trip points into a new cache part; their outcomes and part name."""
    built = Path(staging) / BUCKETS_DIR / "points"
    if not any(built.glob("*/outcomes.parquet")):
        return pl.DataFrame(schema={"trip_id": pl.Int64, "outcome": pl.String, "part": pl.String})
    outcomes = pl.read_parquet(
        _files(built, "*/outcomes.parquet"), hive_partitioning=False, glob=False
    )
    part = trip_cache.new_part_name()
    cache.mkdir(parents=True, exist_ok=True)
    with atomic.replacing(cache / part) as staged:
        files = {"files": _files(built, "*/points.parquet")}
        warehouse.write_parquet(con, "int_bucket_points", files, staged)
    kept = pl.col("outcome") == trip_cache.KEPT
    return outcomes.with_columns(pl.when(kept).then(pl.lit(part)).alias("part"))


def combine_buckets(con: duckdb.DuckDBPyConnection, staging: Path, cache: Path) -> dict[str, int]:
    """Stage the trip points and segments of every current trip, new or cached; trip counts."""
    digests = pl.read_parquet(Path(staging) / BUCKETS_DIR / DIGESTS_FILE, glob=False)
    reused = trip_cache.reused_trips(digests, trip_cache.read_index(cache))
    new = digests.join(_store_new_trips(con, Path(staging), cache), on="trip_id")
    index = pl.concat([reused, new.select(list(trip_cache.INDEX_SCHEMA))]).sort("trip_id")
    counts = trip_cache.dropped_counts(index)
    kept = index.filter(pl.col("part").is_not_null())
    if kept.height:
        _write_trip_points(con, Path(staging), cache, kept)
    trip_cache.write_index(cache, index)
    shutil.rmtree(Path(staging) / BUCKETS_DIR)
    return counts | {"kept": kept.height}


def _write_trip_points(
    con: duckdb.DuckDBPyConnection, staging: Path, cache: Path, kept: pl.DataFrame
) -> None:
    parts = sorted(str(cache / name) for name in kept["part"].unique())
    con.register("trip_index", kept.select("trip_id", "part").to_arrow())
    try:
        params = {"parts": parts}
        warehouse.write_parquet(con, "int_cached_trip_points", params, staging / TRIP_POINTS_FILE)
    finally:
        con.unregister("trip_index")
    segments = warehouse.relation(
        con, "int_staged_segments", {"trip_points_file": str(staging / TRIP_POINTS_FILE)}
    )
    segments.write_parquet(str(staging / UNSPLIT_SEGMENTS_FILE))


def segment_counts(
    trip_counts: dict[str, int], cut: dict[str, int]
) -> tuple[StageCounts, dict[str, int]]:
    """The fct_segments stage counts (trips in, segments out, drops by reason, the split's cuts
    included), and how many trips were interpolated and taken from the cache."""
    dropped = {k: v for k, v in trip_counts.items() if k not in ("trips_in", "interpolated")}
    dropped |= cut
    trips_in, interpolated = trip_counts["trips_in"], trip_counts["interpolated"]
    counts = StageCounts("fct_segments", trips_in, trips_in - sum(dropped.values()), dropped)
    return counts, {"interpolated": interpolated, "cached": trips_in - interpolated}


@task(task_run_name="export-buckets")
def export_buckets_task(
    data_dir: Path, staging: str, buckets: int, cache: str, settings: WarehouseConfig
) -> tuple[list[str], int]:
    """Prefect task over `export_buckets`: the buckets and their points; says how many trips
    the cache already holds."""
    with warehouse.connect(Path(data_dir), read_only=True, settings=settings) as con:
        names, reused, points = export_buckets(con, Path(staging), buckets, Path(cache))
    progress.report(f"prepare: {reused:,} trips unchanged since the last prepare (cached)")
    return names, points


@task(task_run_name="trip-points-{bucket}")
def bucket_task(
    staging: str, bucket: str, interpolate: InterpolateConfig, segments: SegmentsConfig
) -> int:
    """Prefect task over `build_bucket`; runs on the configured task runner."""
    return build_bucket(Path(staging), bucket, interpolate, segments)


@task(task_run_name="combine-trip-points")
def combine_task(
    data_dir: Path,
    staging: str,
    cache: str,
    built: list[int],
    segments: SegmentsConfig,
    settings: WarehouseConfig,
) -> dict[str, int]:
    """Merge new and cached trips; trips in and dropped per reason; an error when none is kept."""
    with warehouse.connect(Path(data_dir), read_only=True, settings=settings) as con:
        counts = combine_buckets(con, Path(staging), Path(cache))
    require_trips(counts.pop("kept"), counts["trips_in"], segments.min_duration_h)
    trips, new = counts["trips_in"], sum(built)
    progress.report(f"prepare: {trips:,} trips, {new:,} of them interpolated in this prepare")
    return counts | {"interpolated": new}
