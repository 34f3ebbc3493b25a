"""Benchmark trajectory preparation on the NY Harbor week tiled to ≥ 5 M raw points.

Interpolation + features, one core and two, against a bare PchipInterpolator loop over the same
trips; window building and the bytes windows hold versus the feature arrays; peak memory.
Prints figures measured in this run; asserts nothing.
"""

import argparse
import resource
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from scipy.interpolate import PchipInterpolator

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))
sys.path.insert(0, str(REPO / "bench"))


def bare_loop(tracks, step_s: float) -> int:
    """The floor: PCHIP of lat, lon, SOG, sin/cos COG per trip, nothing else."""
    from tasks.trajectory.interpolate import trip_bounds

    bounds, produced = trip_bounds(tracks.trip_id), 0
    for start, stop in zip(bounds[:-1], bounds[1:], strict=True):
        t = tracks.t_s[start:stop] - tracks.t_s[start]
        if stop - start < 2 or t[-1] <= 0:
            continue
        psi = np.radians(tracks.cog_deg[start:stop])
        values = np.column_stack(
            [
                tracks.lat[start:stop],
                tracks.lon[start:stop],
                tracks.sog_kn[start:stop],
                np.sin(psi),
                np.cos(psi),
            ]
        )
        grid = np.arange(int(t[-1] // step_s) + 1) * step_s
        produced += len(PchipInterpolator(t, values, axis=0)(grid))
    return produced


def timed(fn):
    started = time.perf_counter()
    result = fn()
    return result, time.perf_counter() - started


def _cleaned_tracks(rows: int) -> tuple:
    """Tile the NY week to `rows`, run the SQL stages; raw tracks, trips and vessels."""
    from sql_stages import tile_archive

    from tasks import warehouse
    from tasks.cleaning import sql_stages
    from tasks.cleaning.tracks import read_tracks
    from tasks.config import CleanConfig

    with tempfile.TemporaryDirectory(prefix="vessel-pinn-bench-") as tmp:
        workdir = Path(tmp)
        files = tile_archive(workdir, rows)
        config = CleanConfig(ship_types="all")
        con = warehouse.connect(workdir / "wh")
        warehouse.build(con, "stg_positions", {"archive_files": files})
        sql_stages.build_clean(con, sql_stages.clean_params(config, {}))
        sql_stages.build_trips(con, config)
        tracks, trips = read_tracks(con)
        vessels = con.sql("select mmsi, ship_type from int_tracks").pl()
        con.close()
    return tracks, trips, vessels


def _interpolation(tracks: object, trips: object) -> object:
    """Time the bare PCHIP loop against our stage on 1 and 2 workers; the trip points."""
    from tasks.config import InterpolateConfig, SegmentsConfig
    from tasks.prepare.trip_points.build import build_trip_points

    grid_points, bare_s = timed(lambda: bare_loop(tracks, 120.0))
    segments = SegmentsConfig()
    one = InterpolateConfig(workers=1)
    two = InterpolateConfig(workers=2)
    (frame, _), one_s = timed(lambda: build_trip_points(tracks, trips, one, segments))
    (frame2, _), two_s = timed(lambda: build_trip_points(tracks, trips, two, segments))
    assert frame.equals(frame2)
    bare_rate, one_rate, two_rate = grid_points / bare_s, grid_points / one_s, grid_points / two_s
    print(f"grid points: {grid_points:,}; kept after features and ≥ 3 h: {frame.height:,}")
    print(f"bare PCHIP loop, 1 core      {bare_rate / 1e6:6.3f} M points/s")
    print(
        f"our stage, 1 core            {one_rate / 1e6:6.3f} M points/s  "
        f"({one_rate / bare_rate:.2f}x bare; target ≥ 0.8)"
    )
    print(
        f"our stage, 2 threads         {two_rate / 1e6:6.3f} M points/s  "
        f"({two_rate / one_rate:.2f}x 1 core; target ≥ 1.3)"
    )
    return frame


def _windows(frame: object, vessels: object) -> None:
    """Time the windows and measure the dataset's index overhead over its feature arrays."""
    import polars as pl

    from tasks.config import SplitConfig, WindowsConfig
    from tasks.dataset.window_dataset import WindowDataset
    from tasks.prepare.split.by_vessel import split_vessels
    from tasks.prepare.windows import build_windows, save_windows, split_arrays

    segs = (
        frame.group_by("segment_id")
        .agg(pl.col("mmsi").first())
        .join(vessels, on="mmsi", how="left")
    )
    segs = segs.join(split_vessels(segs.select("mmsi", "ship_type"), SplitConfig()), on="mmsi")
    started = time.perf_counter()
    arrays = split_arrays(frame, segs)
    scaler, stats, index = build_windows(arrays, WindowsConfig(), 120.0)
    print(
        f"windows: {index.height:,} over 3 horizons, built in {time.perf_counter() - started:.2f} s"
    )
    with tempfile.TemporaryDirectory(prefix="vessel-pinn-windows-") as tmp:
        save_windows(Path(tmp), arrays, scaler, stats, index)
        data = WindowDataset(Path(tmp), "train", horizon=15, input_steps=15)
        features = data.scaled.nbytes + data.raw.nbytes
        held = data.held_bytes()
        x, _, _ = data.batch(np.arange(min(len(data), 1024)))
        print(
            f"train split, horizon 15: feature arrays {features / 1e6:,.1f} MB; the dataset's "
            f"{len(data):,} windows add {held / 1e6:,.1f} MB of index: "
            f"{(features + held) / features:.3f}x (target ≤ 1.1; "
            "materialised inputs alone would be "
            f"{len(data) * 15 * 6 * 4 / features:.1f}x)"
        )
        del data, x


def main() -> None:
    # The stages are imported inside the helpers: spawned interpolation workers re-import this.
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--rows", type=int, default=10_000_000, help="raw rows to tile to")
    args = parser.parse_args()
    tracks, trips, vessels = _cleaned_tracks(args.rows)
    print(f"raw points into interpolation: {len(tracks):,} in {len(trips):,} trips")
    frame = _interpolation(tracks, trips)
    _windows(frame, vessels)
    print(f"peak memory {resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1e6:.2f} GB")


if __name__ == "__main__":
    main()
