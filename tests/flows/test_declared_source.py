"""A user's own CSV, declared under [sources.NAME] with anonymised ids: train, then predict."""

import polars as pl
import pytest
from typer.testing import CliRunner

from flows.cli import app
from flows.ingest import ingest_flow
from flows.prepare import prepare_flow
from flows.train_grid import train_flow
from tasks.config import load_config
from tasks.ingest.parsing import parse_positions
from tasks.ingest.readers import read_raw
from tasks.ingest.sources import TRACKTABLE
from tasks.samples import bundled_sample_path

pytestmark = pytest.mark.slow  # trains models

CONFIG = """
[ingest]
bundled_sample = false

[clean]
ship_types = "all"

[windows]
horizons = [5]

[train]
epochs = 1
patience = 1
max_train_windows = 300
max_validation_windows = 200

[grid]
architectures = ["lstm"]
sizes = ["basic"]
targets = ["residual"]
orders = [0]
lambdas = [0.1]
horizons = [5]
seeds = [0]

[executor]
kind = "process"
workers = 1

[sources.fjord]
columns = { mmsi = "boat", ts = "time", lat = "y", lon = "x" }
timestamp_format = "%Y-%m-%d %H:%M:%S"
mmsi_is_real = false
"""


def fjord_csv(frame: pl.DataFrame, path):
    """The positions under the user's own column names, ids anonymised to small numbers."""
    frame.select(
        pl.col("mmsi").rank("dense").cast(pl.Int64).alias("boat"),
        pl.col("ts").dt.strftime("%Y-%m-%d %H:%M:%S").alias("time"),
        pl.col("lat").alias("y"),
        pl.col("lon").alias("x"),
    ).write_csv(path)
    return path


@pytest.fixture(scope="module")
def fjord(tmp_path_factory):
    root = tmp_path_factory.mktemp("fjord")
    week = bundled_sample_path()
    positions = parse_positions(read_raw(week, TRACKTABLE), TRACKTABLE, week.name).frame
    cut = pl.datetime(2020, 12, 7)
    history = fjord_csv(positions.filter(pl.col("ts") < cut), root / "fjord_history.csv")
    later = fjord_csv(positions.filter(pl.col("ts") >= cut), root / "fjord_last_day.csv")
    config = root / "fjord.toml"
    config.write_text(CONFIG)
    data = root / "data"
    ingest_flow([str(history)], load_config(config), data)
    prepare_flow(load_config(config), data)
    outcome = train_flow(load_config(config), data)
    return root, config, data, later, outcome


def predict(config, data, run, input_path, out):
    args = ["predict", "--run", run, "--input", str(input_path), "--out", str(out)]
    result = CliRunner().invoke(app, [*args, "--config", str(config), "--data-dir", str(data)])
    assert result.exit_code == 0, result.output
    return pl.read_parquet(out)


def test_a_declared_source_is_detected_trained_and_predicted_with_fix_ages(fjord):
    root, config, data, later, outcome = fjord
    assert outcome["trained"] == 1
    frame = predict(config, data, "best", later, root / "next.parquet")  # no --source
    predicted = frame.filter(pl.col("status") == "predicted")
    assert predicted["mmsi"].n_unique() > 0 and predicted["mmsi"].max() < 1000  # anonymised ids
    assert predicted["last_fix_age_s"].null_count() == 0
    assert predicted["last_fix_age_s"].is_between(0, 30 * 60).all()  # stale ones are skipped
    assert (predicted["ts"] > predicted["last_fix_ts"]).all()
    stale = frame.filter(pl.col("reason").str.contains("before the newest position"))
    assert (stale["last_fix_age_s"] > 30 * 60).all()


def test_a_baseline_run_predicts_too(fjord):
    from tasks import warehouse

    root, config, data, later, _ = fjord
    con = warehouse.connect(data, read_only=True)
    try:
        (run_id,) = con.execute("select run_id from runs where architecture = 'cv'").fetchone()
    finally:
        con.close()
    frame = predict(config, data, run_id, later, root / "cv.parquet")
    assert frame.filter(pl.col("status") == "predicted").height > 0
    assert set(frame["run_id"]) == {run_id}


def test_an_input_with_nothing_usable_writes_an_empty_file_and_the_skipped_list(fjord):
    root, config, data, _, _ = fjord
    single = root / "single_reports.csv"
    single.write_text(
        "boat,time,y,x\n1,2020-12-08 10:00:00,40.6,-74.0\n2,2020-12-08 10:01:00,40.7,-74.1\n"
    )
    frame = predict(config, data, "best", single, root / "none.parquet")
    assert frame.filter(pl.col("status") == "predicted").height == 0
    assert sorted(frame["mmsi"]) == [1, 2] and frame["reason"].null_count() == 0
