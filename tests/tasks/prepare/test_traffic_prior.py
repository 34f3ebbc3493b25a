"""The traffic prior: training vessels only, bit for bit; lanes that keep their directions apart."""

import shutil
from datetime import datetime, timedelta
from pathlib import Path

import duckdb
import numpy as np
import polars as pl
import pyarrow.parquet as pq
import pytest

from models.geodesy import from_local_m, haversine_m
from tasks import warehouse
from tasks.config import PriorConfig
from tasks.dataset.baseline_rules import baseline_rules
from tasks.dataset.files import SEGMENTS_FILE, TRAFFIC_CELLS_FILE, TRIP_POINTS_FILE, fold_cells_file
from tasks.dataset.relative import cv_positions_deg
from tasks.dataset.traffic_prior import lanes_forecast, load_prior
from tasks.prepare.traffic_cells import build_traffic_prior

STEP_S = 120.0
LAT0, LON0 = 29.0, -94.0


def _copy_version(source: Path, target: Path) -> Path:
    target.mkdir()
    for name in (TRIP_POINTS_FILE, SEGMENTS_FILE):
        shutil.copy(Path(source) / name, target / name)
    return target


def test_the_prior_is_the_same_bit_for_bit_whatever_the_test_vessels_do(ny_windows, tmp_path):
    kept = _copy_version(Path(ny_windows.folder), tmp_path / "kept")
    moved = _copy_version(Path(ny_windows.folder), tmp_path / "moved")
    segments = pl.read_parquet(moved / SEGMENTS_FILE)
    held_out = segments.filter(pl.col("split") != "train")["segment_id"]
    assert held_out.len() > 0
    points = pl.read_parquet(moved / TRIP_POINTS_FILE)
    other = pl.col("segment_id").is_in(held_out.implode())
    points = points.with_columns(
        pl.when(other).then(pl.col("lat") + 0.01).otherwise(pl.col("lat")).alias("lat"),
        pl.when(other).then(pl.col("sog_mps") * 2).otherwise(pl.col("sog_mps")).alias("sog_mps"),
        pl.when(other).then(360 - pl.col("cog_deg")).otherwise(pl.col("cog_deg")).alias("cog_deg"),
    )
    points.write_parquet(moved / TRIP_POINTS_FILE)
    rows = [build_traffic_prior(folder, PriorConfig(), STEP_S, 5) for folder in (kept, moved)]
    assert rows[0] == rows[1] > 0
    first, second = (pq.read_table(f / TRAFFIC_CELLS_FILE) for f in (kept, moved))
    assert first.equals(second)
    trained = pl.read_parquet(kept / TRIP_POINTS_FILE).filter(~other).height
    assert pl.from_arrow(first)["points"].sum() == trained


def test_the_gate_check_finds_a_prior_that_counts_held_out_vessels(ny_windows, tmp_path):
    folder = _copy_version(Path(ny_windows.folder), tmp_path / "v")
    build_traffic_prior(folder, PriorConfig(), STEP_S, 5)
    con = duckdb.connect()
    views = {"fct_traffic_cells": TRAFFIC_CELLS_FILE, "fct_trip_points": TRIP_POINTS_FILE}
    for view, name in views.items():
        con.execute(f"create view {view} as select * from read_parquet('{folder / name}')")
    segments = pl.read_parquet(folder / SEGMENTS_FILE)
    con.register("fct_segments", segments)
    check = "check_prior_from_training"
    assert warehouse.run_query(con, check, {}).to_pylist() == [{"value": 0}]
    test_segment = segments.filter(pl.col("split") == "test")["segment_id"][0]
    relabelled = segments.with_columns(
        pl.when(pl.col("segment_id") == test_segment)
        .then(pl.lit("train"))
        .otherwise(pl.col("split"))
        .alias("split")
    )
    con.unregister("fct_segments")
    con.register("fct_segments", relabelled)
    assert warehouse.run_query(con, check, {}).to_pylist()[0]["value"] > 0


def _track(mmsi: int, heading_east: bool, start: datetime) -> pl.DataFrame:
    """A vessel at 5 m/s along the channel (y = 0), turning 90° to its left at x = 5 km: the
    eastbound lane turns north, the westbound lane south."""
    speed, steps = 5.0, 40
    sign = 1.0 if heading_east else -1.0
    x0 = 0.0 if heading_east else 10_000.0
    distance = speed * STEP_S * np.arange(steps)
    straight = np.minimum(distance, 5_000.0)
    beyond = np.maximum(distance - 5_000.0, 0.0)
    east, north = x0 + sign * straight, sign * beyond
    turned = beyond > 0
    cog = np.where(turned, 0.0 if heading_east else 180.0, 90.0 if heading_east else 270.0)
    lat, lon = from_local_m(north, east - 5_000.0, LAT0, LON0)
    return pl.DataFrame(
        {
            "segment_id": np.full(steps, mmsi, dtype=np.int64),
            "mmsi": np.full(steps, mmsi, dtype=np.int64),
            "ts": [start + timedelta(seconds=STEP_S * i) for i in range(steps)],
            "lat": lat,
            "lon": lon,
            "sog_mps": np.full(steps, speed),
            "cog_deg": cog,
        }
    )


def _two_lanes(folder: Path, config: PriorConfig) -> None:
    start = datetime(2020, 1, 1)
    tracks = [_track(100 + i, i % 2 == 0, start + timedelta(hours=i)) for i in range(12)]
    points = pl.concat(tracks)
    segments = (
        points.group_by("segment_id", "mmsi")
        .len("points")
        .with_columns(pl.lit("train").alias("split"))
    )
    folder.mkdir()
    points.write_parquet(folder / TRIP_POINTS_FILE)
    segments.sort("segment_id").write_parquet(folder / SEGMENTS_FILE)
    build_traffic_prior(folder, config, STEP_S, 15)


@pytest.mark.parametrize("eastbound", [True, False])
def test_lanes_predict_each_lanes_turn_and_keep_the_directions_apart(tmp_path, eastbound):
    config = PriorConfig(cell_m=500.0, sectors=8)
    _two_lanes(tmp_path / "lanes", config)
    prior = load_prior(tmp_path / "lanes", config)
    truth = _track(999, eastbound, datetime(2020, 2, 1))
    fix = 5  # 3 km along the channel, 2 km before the bend
    raw = truth.select("lat", "lon", "sog_mps", "cog_deg").to_numpy()
    origin = np.concatenate([raw[fix : fix + 1], np.zeros((1, 2))], axis=1)  # (1, 6)
    horizon = 15
    future = raw[fix + 1 : fix + 1 + horizon, :2]
    lanes = lanes_forecast(prior, origin, horizon, STEP_S)[0]  # (H, 2)
    cv = cv_positions_deg(origin, horizon, STEP_S)[0]
    lanes_error = haversine_m(lanes[:, 0], lanes[:, 1], future[:, 0], future[:, 1])
    cv_error = haversine_m(cv[:, 0], cv[:, 1], future[:, 0], future[:, 1])
    assert cv_error[-1] > 2_000  # CV sails straight on past the bend
    assert lanes_error[-1] < 0.25 * cv_error[-1]
    north_of_cv = lanes[-1, 0] - cv[-1, 0]
    assert north_of_cv > 0 if eastbound else north_of_cv < 0  # each lane's own turn


def test_lanes_are_constant_velocity_where_the_prior_knows_nothing(tmp_path):
    config = PriorConfig()
    _two_lanes(tmp_path / "lanes", config)
    prior = load_prior(tmp_path / "lanes", config)
    far = np.array([[LAT0 + 1.0, LON0, 5.0, 90.0, 0.0, 0.0]])
    np.testing.assert_allclose(
        lanes_forecast(prior, far, 10, STEP_S), cv_positions_deg(far, 10, STEP_S), atol=1e-9
    )


def test_a_version_with_a_prior_offers_the_lanes_baseline(ny_windows, tmp_path):
    assert set(baseline_rules(Path(ny_windows.folder))) == {"stationary", "cv", "ctra", "lanes"}
    bare = tmp_path / "bare"
    shutil.copytree(ny_windows.folder, bare)
    (bare / TRAFFIC_CELLS_FILE).unlink()
    assert set(baseline_rules(bare)) == {"stationary", "cv", "ctra"}


def test_each_fold_prior_leaves_out_exactly_its_fold_of_training_vessels(ny_windows, tmp_path):
    folder = _copy_version(Path(ny_windows.folder), tmp_path / "v")
    config = PriorConfig(folds=3)
    build_traffic_prior(folder, config, STEP_S, 5)
    segments = pl.read_parquet(folder / SEGMENTS_FILE).filter(pl.col("split") == "train")
    points = pl.read_parquet(folder / TRIP_POINTS_FILE).join(
        segments.select("segment_id"), on="segment_id"
    )
    for fold in range(3):
        cells = pl.read_parquet(folder / fold_cells_file(fold))
        kept = points.filter(pl.col("mmsi") % 3 != fold).height
        assert cells["points"].sum() == kept < points.height


def test_training_windows_read_the_prior_without_their_own_vessel(ny_windows):
    from tasks.dataset.context import lane_inputs
    from tasks.dataset.window_dataset import WindowDataset
    from tasks.runs.run_data import encoding_for
    from tasks.runs.spec import RunSpec

    spec = RunSpec("lstm", "basic", 0, 0.0, 10, 0, target="residual", frame="course")
    code = encoding_for(ny_windows, RunSpec(**{**spec.__dict__, "context": "lanes"}))
    plain = encoding_for(ny_windows, spec).features
    train = WindowDataset(Path(ny_windows.folder), "train", 10, 15)
    rows = np.arange(min(len(train), 300))
    x, _, state = train.batch(rows, code)
    folds = train.vessel_folds(rows, len(code.fold_priors))
    groups = train.ship_groups(rows)
    unit = code.stats.output_scale_m["residual-h10"]
    fold = int(folds[0])
    mine = folds == fold
    own = lane_inputs(
        code.fold_priors[fold], state.numpy()[mine], groups[mine], 10, STEP_S, "course", unit
    )
    whole = lane_inputs(code.prior, state.numpy()[mine], groups[mine], 10, STEP_S, "course", unit)
    np.testing.assert_array_equal(x[mine, -1, plain:].numpy(), own)
    assert not np.array_equal(own, whole)  # the whole prior holds the vessel's own track
    test = WindowDataset(Path(ny_windows.folder), "test", 10, 15)
    assert test.vessel_folds(np.arange(3), 5) is None  # held-out windows read the whole prior


def _months_of_tracks(folder: Path, february_shift_deg: float = 0.0) -> None:
    """Six tracks in January and six in February 2020, all training; February's moved north."""
    tracks = []
    for i in range(12):
        start = datetime(2020, 1 + i // 6, 10, i)
        track = _track(100 + i, i % 2 == 0, start)
        if i >= 6:
            track = track.with_columns(pl.col("lat") + february_shift_deg)
        tracks.append(track)
    points = pl.concat(tracks)
    segments = points.group_by("segment_id", "mmsi").len("points")
    folder.mkdir(exist_ok=True)
    points.write_parquet(folder / TRIP_POINTS_FILE)
    segments.with_columns(pl.lit("train").alias("split")).sort("segment_id").write_parquet(
        folder / SEGMENTS_FILE
    )


def _kept(data: Path) -> dict[str, int]:
    return {p.name: p.stat().st_mtime_ns for p in data.glob("cache/prior_parts/*/*.parquet")}


def test_each_month_is_summed_once_and_a_changed_month_alone_again(tmp_path):
    config, data, version = PriorConfig(cell_m=500.0, sectors=8), tmp_path / "data", tmp_path / "v"
    _months_of_tracks(version)
    build_traffic_prior(version, config, STEP_S, 15, data_dir=data)
    first, prior = _kept(data), pq.read_table(version / TRAFFIC_CELLS_FILE)
    assert sorted(name.split("-")[0] for name in first) == ["part", "part", "sums", "sums"]
    build_traffic_prior(version, config, STEP_S, 15, data_dir=data)
    assert _kept(data) == first and pq.read_table(version / TRAFFIC_CELLS_FILE).equals(prior)
    _months_of_tracks(version, february_shift_deg=0.001)
    build_traffic_prior(version, config, STEP_S, 15, data_dir=data)
    second = _kept(data)
    january = [name for name in first if name.startswith("part-2020-01")]
    assert january and second[january[0]] == first[january[0]]  # January was not summed again
    assert len(second) == 4 and len(set(second) - set(first)) == 2  # February, sums through it
    changed = pq.read_table(version / TRAFFIC_CELLS_FILE)
    assert not changed.equals(prior)
    fresh = tmp_path / "fresh"
    _months_of_tracks(fresh, february_shift_deg=0.001)
    build_traffic_prior(fresh, config, STEP_S, 15, data_dir=tmp_path / "other")
    assert pq.read_table(fresh / TRAFFIC_CELLS_FILE).equals(changed)  # bit for bit
