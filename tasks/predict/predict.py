"""Using a trained run: the latest interpolated steps of each vessel in a new dump, predicted."""

import math
import tempfile
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

import duckdb
import numpy as np
import polars as pl
import pyarrow.parquet as pq
import torch

from models.gaussian import forecast
from tasks import atomic, warehouse
from tasks.cleaning import sql_stages
from tasks.cleaning.tracks import read_tracks
from tasks.config import Config
from tasks.dataset.baseline_rules import baseline_rules
from tasks.dataset.facts import load_prepared
from tasks.dataset.version import current_version
from tasks.ingest.files import ingest_file
from tasks.outputs import OutputError, check_output, marker, parquet_written_by
from tasks.paths import DataDir
from tasks.runs.folder import RunFolder
from tasks.runs.forecasts import course_covariance_m, load_model, region_parts
from tasks.runs.regions import (
    ELLIPSE_COLUMNS,
    REGION_COLUMNS,
    Regions,
    ellipse_axes,
    region_columns,
)
from tasks.runs.run_data import encoding_for
from tasks.runs.spec import PreparedWindows, RunSpec
from tasks.ship_types import ship_group_codes
from tasks.trajectory.interpolate import Tracks, interpolate_tracks
from tasks.trajectory.kinematics import FEATURES, add_features


def resolve_run(con: duckdb.DuckDBPyConnection, run: str) -> dict[str, Any]:
    """The `runs` row of RUN_ID (a model or a baseline), or of the selected model run with the
    lowest validation ADE (`best`)."""
    needed = ("stg_runs", "fct_selected_runs") if run == "best" else ("stg_runs",)
    if not all(warehouse.has_relation(con, name) for name in needed):
        raise warehouse.StageError(
            f"no completed runs to predict with ({run!r}): run `vessel-pinn train` first"
        )
    if run == "best":
        best = {"data_version": current_version(con)}
        rows = warehouse.run_query(con, "int_best_model_run", best).to_pylist()
    else:
        rows = warehouse.run_query(con, "predict_run", {"r": run}).to_pylist()
    if not rows:
        hint = "vessel-pinn sql 'select run_id, kind, val_ade_m from runs'"
        raise warehouse.StageError(f"no completed run {run!r}; list them with: {hint}")
    return rows[0]


@dataclass(frozen=True)
class LatestSteps:
    """Each vessel's latest steps, the skipped ones with a reason, and the input's newest fix."""

    ready: dict[int, pl.DataFrame]
    skipped: dict[int, str]
    newest_s: float | None  # epoch seconds of the newest position in the input
    ship_types: dict[int, int | None] = field(default_factory=dict)  # as the input reports them


def latest_steps(
    input_path: Path, config: Config, input_steps: int, source: str | None = None
) -> LatestSteps:
    """Per vessel, its latest trip's last `input_steps` feature rows; the others with a reason."""
    clean = config.clean.model_copy(update={"min_points": 1})  # recent history, not 300 points
    with tempfile.TemporaryDirectory(prefix="vessel-pinn-predict-") as tmp:
        ingest_file(input_path, Path(tmp), config.ingest, config.sources, source)
        con = warehouse.connect(Path(tmp))
        vessels = {m for (m,) in warehouse.fetch(con, "predict_vessels")}
        newest = warehouse.fetch(con, "predict_newest_fix")[0][0]
        sql_stages.build_clean(con, sql_stages.clean_params(clean, config.sources))
        sql_stages.build_trips(con, clean)
        tracks, trips = read_tracks(con)
        types = dict(warehouse.fetch(con, "predict_ship_types"))
        con.close()
    empty = len(tracks.trip_id) == 0  # nothing left after cleaning: every vessel is skipped
    ready, skipped = ({}, {}) if empty else _ready_vessels(tracks, trips, config, input_steps)
    for mmsi in vessels - set(ready) - set(skipped):
        skipped[mmsi] = (
            "no positions left after cleaning (see the cleaning rules) or a single report"
        )
    return LatestSteps(ready, skipped, newest, types)


def _ready_vessels(
    tracks: Tracks, trips: pl.DataFrame, config: Config, input_steps: int
) -> tuple[dict[int, pl.DataFrame], dict[int, str]]:
    grid, _ = interpolate_tracks(
        tracks, config.interpolate.step_s, config.interpolate.interpolation
    )
    vessel_of = trips.select("trip_id", "mmsi")  # the trips' own vessel, not a decoded id
    points = pl.DataFrame(add_features(grid)).join(vessel_of, on="trip_id", how="left")
    latest = points.filter(pl.col("trip_id") == pl.col("trip_id").max().over("mmsi"))
    ready, skipped = {}, {}
    for (mmsi,), part in latest.group_by("mmsi"):
        if part.height >= input_steps:
            ready[mmsi] = part.sort("t_s").tail(input_steps)
        else:
            skipped[mmsi] = (
                f"latest trip has {part.height} interpolated steps; the model needs {input_steps}"
            )
    return ready, skipped


Predictor = Callable[[np.ndarray, np.ndarray], tuple[np.ndarray, np.ndarray | None]]


def _predictor(data: DataDir, chosen: dict[str, Any], config: Config) -> Predictor:
    """raw (V, W_in, 6) features and ship-type groups (V,) → (V, H, 2) predicted lat/lon and,
    for a Gaussian model, Σ (V, H, 2, 2) in course-frame metres, for a model or a baseline run."""
    horizon, step_s = chosen["horizon"], config.interpolate.step_s
    folder = str(data.prepared(chosen["data_version"]))  # not a stored folder: a copied dir works
    if chosen["kind"] == "baseline":  # `lanes` reads the prior of the version it was scored on
        rule = baseline_rules(Path(folder))[chosen["architecture"]]
        return lambda raw, _: (rule(np.ascontiguousarray(raw[:, -1]), horizon, step_s), None)
    windows = PreparedWindows(folder, config.windows.input_steps, step_s)
    fields = (
        "architecture",
        "size",
        "physics_order",
        "lam",
        "horizon",
        "seed",
        "earth",
        "kinematics",
    )
    extra = ("target", "frame", "step_inputs", "position_inputs")
    spec = RunSpec(*(chosen[f] for f in fields), *(chosen[f] for f in extra))
    context = chosen.get("context") or "none"
    spec = replace(spec, trained_horizon=chosen.get("trained_horizon"), context=context)
    spec = replace(spec, residual_over=chosen.get("residual_over") or "cv")
    encoding = encoding_for(windows, spec)
    model = load_model(spec, encoding, RunFolder(data.run(chosen["run_id"])))
    model.eval()

    def predict(raw: np.ndarray, groups: np.ndarray) -> tuple[np.ndarray, np.ndarray | None]:
        state = np.ascontiguousarray(raw[:, -1])
        with torch.no_grad():
            mean, chol = forecast(
                model(torch.from_numpy(encoding.inputs(raw, groups))), encoding.gain
            )
        chol = None if chol is None else chol[:, :horizon]  # a longer model's first steps
        sigma = course_covariance_m(chol, encoding, state)
        return encoding.to_latlon(mean[:, :horizon].numpy(), state), sigma

    return predict


def _regions(
    regions: Regions | None, sigma: np.ndarray | None, raw: np.ndarray, step_s: float
) -> pl.DataFrame | None:
    """The region columns and 90 % ellipse axes of every vessel and step (V × H rows)."""
    if regions is None:
        return None  # a run from before regions
    state = np.ascontiguousarray(raw[:, -1])
    parts = region_parts(sigma, state, regions.shape, step_s)
    frame = pl.DataFrame(region_columns(parts, state, regions))
    axes = ellipse_axes(frame).rename(lambda c: f"ellipse90_{c}")
    return pl.concat([frame, axes], how="horizontal")


def _stale(latest: LatestSteps, max_age_s: float) -> dict[int, str]:
    """Vessels whose last fix is older than `max_age_s` before the input's newest position."""
    stale = {}
    for mmsi, part in latest.ready.items():
        age = (latest.newest_s or 0.0) - part["t_s"][-1]
        if age > max_age_s:
            stale[mmsi] = (
                f"last fix {age / 3600:.1f} h before the newest position in the input "
                f"(more than --max-age-min {max_age_s / 60:g})"
            )
    return stale


def _as_prepared(data: DataDir, chosen: dict[str, Any], config: Config) -> Config:
    """The config with the cleaning, interpolation and window settings the run's data had.

    The time range is dropped: new positions are outside the period trained on by nature.
    """
    folder = data.prepared(chosen["data_version"])
    shaped = load_prepared(folder).shaped(config) if folder.is_dir() else config
    clean = shaped.clean.model_copy(update={"time_start": None, "time_end": None})
    return shaped.model_copy(update={"clean": clean})


def predict_file(
    con: duckdb.DuckDBPyConnection,
    data: DataDir,
    run: str,
    input_path: Path,
    config: Config,
    source: str | None = None,
    max_age_min: float = 30.0,
) -> pl.DataFrame:
    """One row per vessel and step: predicted lat/lon, or the reason the vessel was skipped."""
    chosen = resolve_run(con, run)
    config = _as_prepared(data, chosen, config)
    predict = _predictor(data, chosen, config)
    latest = latest_steps(input_path, config, config.windows.input_steps, source)
    stale = _stale(latest, max_age_min * 60)
    ready = {m: p for m, p in latest.ready.items() if m not in stale}
    rows = []
    if ready:
        mmsis = sorted(ready)
        raw = np.stack([ready[m].select(FEATURES).to_numpy() for m in mmsis])  # (V, W_in, 6)
        groups = np.asarray(ship_group_codes([latest.ship_types.get(m) for m in mmsis]))
        pred, sigma = predict(raw, groups)  # (V, H, 2), (V, H, 2, 2) or None
        regions = RunFolder(data.run(chosen["run_id"])).regions()
        region = _regions(regions, sigma, raw, config.interpolate.step_s)
        for i, mmsi in enumerate(mmsis):
            rows += _vessel_rows(mmsi, pred[i], ready[mmsi]["t_s"][-1], latest, config)
        if region is not None:  # window-major, like the rows
            rows = [
                row | extra for row, extra in zip(rows, region.iter_rows(named=True), strict=True)
            ]
    for mmsi, reason in sorted((latest.skipped | stale).items()):
        last = latest.ready[mmsi]["t_s"][-1] if mmsi in latest.ready else None
        rows.append(_row(mmsi, None, None, None, None, "skipped", reason, *_age(last, latest)))
    frame = pl.DataFrame(rows, schema=OUTPUT_SCHEMA | REGION_SCHEMA)
    return frame.with_columns(
        pl.lit(chosen["run_id"]).alias("run_id"),
        pl.lit(chosen["data_version"]).alias("data_version"),
    )


def _age(last_s: float | None, latest: LatestSteps) -> tuple[datetime | None, float | None]:
    if last_s is None:
        return None, None
    when = datetime.fromtimestamp(last_s, UTC).replace(tzinfo=None)
    return when, (latest.newest_s or last_s) - last_s


def _vessel_rows(
    mmsi: int, pred: np.ndarray, last_s: float, latest: LatestSteps, config: Config
) -> list[dict[str, Any]]:
    rows = []
    for step in range(pred.shape[0]):
        seconds = last_s + (step + 1) * config.interpolate.step_s
        when = datetime.fromtimestamp(seconds, UTC).replace(tzinfo=None)
        lat, lon = float(pred[step, 0]), float(pred[step, 1])
        rows.append(_row(mmsi, step + 1, when, lat, lon, "predicted", None, *_age(last_s, latest)))
    return rows


OUTPUT_SCHEMA = {
    "mmsi": pl.Int64,
    "step": pl.Int32,
    "ts": pl.Datetime("us"),
    "lat": pl.Float64,
    "lon": pl.Float64,
    "status": pl.String,
    "reason": pl.String,
    "last_fix_ts": pl.Datetime("us"),
    "last_fix_age_s": pl.Float64,
}


REGION_SCHEMA = dict.fromkeys(
    (*REGION_COLUMNS, *(f"ellipse90_{c}" for c in ELLIPSE_COLUMNS)), pl.Float64
)


def _row(*values: Any) -> dict[str, Any]:
    return dict(zip(OUTPUT_SCHEMA, values, strict=True))


def write_predictions(
    data_dir: Path,
    run: str,
    input_path: Path,
    out: Path,
    config: Config,
    source: str | None = None,
    max_age_min: float = 30.0,
) -> tuple[int, int]:
    """`predict_file` written atomically to `out` (Parquet); vessels predicted and rows skipped.

    `out` may replace only a file an earlier `predict` wrote, never one in the data dir."""
    if not math.isfinite(max_age_min) or max_age_min <= 0:
        raise OutputError(f"--max-age-min must be a number of minutes above 0, not {max_age_min}")
    out = check_output(out, data_dir, parquet_written_by("predict"))
    with warehouse.connect(data_dir, read_only=True) as con:
        frame = predict_file(con, DataDir(data_dir), run, input_path, config, source, max_age_min)
    table = frame.to_arrow()
    with atomic.replacing(out) as staged:
        pq.write_table(table.replace_schema_metadata(marker("predict")), staged, compression="zstd")
    predicted = frame.filter(frame["status"] == "predicted")["mmsi"].n_unique()
    return predicted, frame.filter(frame["status"] == "skipped").height
