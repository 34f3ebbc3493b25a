"""Using a trained run: the latest interpolated steps of each vessel in a new dump, predicted."""

import tempfile
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

import duckdb
import numpy as np
import polars as pl
import torch

from tasks import sql_stages, warehouse
from tasks.config import Config
from tasks.ingest import ingest_file
from tasks.interpolate import interpolate_tracks
from tasks.kinematics import FEATURES, add_features
from tasks.run_data import encoding_for
from tasks.runs import runs_dir
from tasks.specs import PreparedWindows, RunSpec
from tasks.train import new_model
from tasks.trip_points import read_tracks
from tasks.versions import current_version, prepared_dir

BEST_SQL = """
select runs.* from runs
join selected_runs using (kind, architecture, size, target, "order", horizon, lam)
where runs.status = 'completed' and runs.data_version = $v and runs.kind = 'model'
order by runs.val_ade_m limit 1
"""


def resolve_run(con: duckdb.DuckDBPyConnection, run: str) -> dict[str, Any]:
    """The `runs` row of RUN_ID, or of the selected run with the lowest validation ADE (`best`)."""
    if run == "best":
        rows = con.sql(BEST_SQL, params={"v": current_version(con)}).to_arrow_table().to_pylist()
    else:
        rows = con.sql(
            "select * from runs where run_id = $r and status = 'completed'", params={"r": run}
        )
        rows = rows.to_arrow_table().to_pylist()
    if not rows or rows[0]["kind"] != "model":
        hint = "vessel-pinn sql 'select run_id, val_ade_m from runs'"
        raise warehouse.StageError(f"no completed model run {run!r}; list them with: {hint}")
    return rows[0]


def latest_steps(
    input_path: Path, config: Config, input_steps: int
) -> tuple[dict[int, pl.DataFrame], dict[int, str]]:
    """Per vessel, its latest trip's last `input_steps` feature rows; the others with a reason."""
    clean = config.clean.model_copy(update={"min_points": 1})  # recent history, not 300 points
    with tempfile.TemporaryDirectory(prefix="vessel-pinn-predict-") as tmp:
        ingest_file(input_path, Path(tmp), config.ingest, config.sources)
        con = warehouse.connect(Path(tmp))
        vessels = {m for (m,) in con.execute("select distinct mmsi from stg_positions").fetchall()}
        sql_stages.build_clean(con, sql_stages.clean_params(clean, config.sources))
        sql_stages.build_trips(con, clean)
        tracks, _ = read_tracks(con)
        con.close()
    grid, _ = interpolate_tracks(
        tracks, config.interpolate.step_s, config.interpolate.interpolation
    )
    points = pl.DataFrame(add_features(grid)).with_columns(
        (pl.col("trip_id") // 1_000_000).alias("mmsi")
    )
    latest = points.filter(pl.col("trip_id") == pl.col("trip_id").max().over("mmsi"))
    ready, skipped = {}, {}
    for (mmsi,), part in latest.group_by("mmsi"):
        if part.height >= input_steps:
            ready[mmsi] = part.sort("t_s").tail(input_steps)
        else:
            skipped[mmsi] = (
                f"latest trip has {part.height} interpolated steps; the model needs {input_steps}"
            )
    for mmsi in vessels - set(ready) - set(skipped):
        skipped[mmsi] = (
            "no positions left after cleaning (see the cleaning rules) or a single report"
        )
    return ready, skipped


def predict_file(
    con: duckdb.DuckDBPyConnection, run: str, input_path: Path, config: Config
) -> pl.DataFrame:
    """One row per vessel and step: predicted lat/lon, or the reason the vessel was skipped."""
    chosen = resolve_run(con, run)
    data_dir = warehouse.data_dir_of(con)  # stored folders may name where the data dir was
    folder = str(prepared_dir(data_dir, chosen["data_version"]))
    steps, horizon = config.windows.input_steps, chosen["horizon"]
    windows = PreparedWindows(folder, steps, config.interpolate.step_s)
    fields = ("architecture", "size", "order", "lam", "horizon", "seed", "earth", "kinematics")
    extra = ("target", "frame", "step_inputs", "position_inputs")
    spec = RunSpec(*(chosen[f] for f in fields), *(chosen[f] for f in extra))
    encoding = encoding_for(windows, spec)
    model = new_model(spec, encoding)
    weights = runs_dir(data_dir) / chosen["run_id"] / "model.pt"
    model.load_state_dict(torch.load(weights, weights_only=True))
    model.eval()
    ready, skipped = latest_steps(input_path, config, steps)
    rows = []
    if ready:
        mmsis = sorted(ready)
        raw = np.stack([ready[m].select(FEATURES).to_numpy() for m in mmsis])  # (V, W_in, 6)
        with torch.no_grad():
            out = model(torch.from_numpy(encoding.inputs(raw))).numpy() * encoding.gain
        pred = encoding.to_latlon(out, np.ascontiguousarray(raw[:, -1]))  # (V, H, 2)
        for i, mmsi in enumerate(mmsis):
            last = ready[mmsi]["t_s"][-1]
            for step in range(horizon):
                seconds = last + (step + 1) * config.interpolate.step_s
                when = datetime.fromtimestamp(seconds, UTC).replace(tzinfo=None)
                lat, lon = float(pred[i, step, 0]), float(pred[i, step, 1])
                rows.append(_row(mmsi, step + 1, when, lat, lon, "predicted", None))
    rows += [_row(m, None, None, None, None, "skipped", r) for m, r in sorted(skipped.items())]
    frame = pl.DataFrame(rows, schema=OUTPUT_SCHEMA)
    return frame.with_columns(
        pl.lit(chosen["run_id"]).alias("run_id"),
        pl.lit(chosen["data_version"]).alias("data_version"),
    )


OUTPUT_SCHEMA = {
    "mmsi": pl.Int64,
    "step": pl.Int32,
    "ts": pl.Datetime("us"),
    "lat": pl.Float64,
    "lon": pl.Float64,
    "status": pl.String,
    "reason": pl.String,
}


def _row(
    mmsi: int,
    step: int | None,
    ts: datetime | None,
    lat: float | None,
    lon: float | None,
    status: str,
    reason: str | None,
) -> dict[str, Any]:
    return dict(zip(OUTPUT_SCHEMA, (mmsi, step, ts, lat, lon, status, reason), strict=True))
