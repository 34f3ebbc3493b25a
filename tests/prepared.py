"""Prepared NY Harbor windows built from the pure stage functions (no Prefect), for model tests."""

from pathlib import Path

import polars as pl

from tasks import warehouse
from tasks.cleaning import sql_stages
from tasks.cleaning.tracks import read_tracks
from tasks.config import Config, load_config
from tasks.dataset.files import SEGMENTS_FILE, TRIP_POINTS_FILE
from tasks.ingest.files import ingest_file
from tasks.prepare.split.by_vessel import split_vessels
from tasks.prepare.traffic_cells import build_traffic_prior
from tasks.prepare.trip_points.build import build_trip_points, summarise_segments
from tasks.prepare.windows import build_windows, save_windows, split_arrays
from tasks.runs.spec import PreparedWindows
from tasks.samples import bundled_sample_path
from tests.conftest import CONFIGS


def prepare_ny_week(data_dir: Path) -> PreparedWindows:
    """Ingest the bundled week and run every preparation step into `data_dir/windows` (trip
    points, segments, windows and the traffic prior, as a version folder holds them)."""
    config: Config = load_config(CONFIGS / "demo.toml")
    ingest_file(bundled_sample_path(), data_dir, config.ingest, {})
    con = warehouse.connect(data_dir)
    sql_stages.build_clean(con, sql_stages.clean_params(config.clean, {}))
    sql_stages.build_trips(con, config.clean)
    tracks, trips = read_tracks(con)
    vessels = pl.from_arrow(con.sql("select mmsi, ship_type from int_tracks").to_arrow_table())
    con.close()
    points, _ = build_trip_points(tracks, trips, config.interpolate, config.segments)
    segments = summarise_segments(points, vessels)
    segments = segments.join(split_vessels(segments, config.split), on="mmsi")
    arrays = split_arrays(points, segments)
    scaler, stats, index = build_windows(arrays, config.windows, config.interpolate.step_s)
    folder = data_dir / "windows"
    folder.mkdir()
    save_windows(folder, arrays, scaler, stats, index)
    points.write_parquet(folder / TRIP_POINTS_FILE)
    segments.write_parquet(folder / SEGMENTS_FILE)
    longest = max(config.windows.horizons)
    build_traffic_prior(folder, config.prior, config.interpolate.step_s, longest)
    return PreparedWindows(str(folder), config.windows.input_steps, config.interpolate.step_s)
