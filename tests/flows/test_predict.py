"""`predict` with a trained run on a new day, and a pipeline run with nothing new to do."""

from pathlib import Path

import polars as pl
import pytest

from tasks.config import load_config
from tests.configs import edited_config
from tests.flows.smoke import SMOKE, query

pytestmark = pytest.mark.slow  # trains models


def _predict(args: list[str]) -> None:
    from typer.testing import CliRunner

    from flows.cli import app

    result = CliRunner().invoke(app, ["predict", "--run", "best", *args])
    assert result.exit_code == 0, result.output


def test_predict_with_the_best_run_on_a_new_day(trained, tmp_path):
    from tasks.ingest.parsing import parse_positions
    from tasks.ingest.readers import read_raw
    from tasks.ingest.sources import TRACKTABLE
    from tasks.samples import sample_dir

    data, outcome = trained
    out = tmp_path / "next.parquet"
    day = sample_dir() / "NYHarbor_2020_12_08.traj"
    _predict(["--input", str(day), "--out", str(out), "--config", SMOKE, "--data-dir", str(data)])
    frame = pl.read_parquet(out)
    predicted = frame.filter(pl.col("status") == "predicted")
    skipped = frame.filter(pl.col("status") == "skipped")
    assert predicted.height > 0 and skipped.height > 0
    assert predicted.group_by("mmsi").len()["len"].unique().to_list() == [5]  # the smoke horizon
    assert (
        predicted["lat"].is_between(40.0, 41.5).all()
        and predicted["lon"].is_between(-75.0, -73.0).all()
    )
    assert skipped["reason"].null_count() == 0
    ellipse = predicted.select("ellipse90_major_m", "ellipse90_minor_m", "r50", "r90")
    assert ellipse.null_count().sum_horizontal().item() == 0 and (ellipse.to_numpy() > 0).all()
    assert (predicted["ellipse90_major_m"] >= predicted["ellipse90_minor_m"]).all()
    assert predicted["ellipse90_bearing_deg"].is_between(0.0, 180.0).all()
    assert skipped["r90"].null_count() == skipped.height
    vessels = parse_positions(read_raw(day, TRACKTABLE), TRACKTABLE, day.name).frame["mmsi"]
    assert set(frame["mmsi"]) == set(vessels)  # every vessel is predicted or listed as skipped
    best = query(data, "select run_id from runs where kind = 'model' order by val_ade_m limit 1")
    assert frame["run_id"].unique().to_list() == [best[0][0]]
    assert frame["data_version"].unique().to_list() == [outcome["data_version"]]


def test_predict_shapes_the_input_as_the_runs_data_was_not_as_the_config_says_now(
    trained, tmp_path
):

    from tasks.samples import sample_dir

    data, _ = trained
    later = tmp_path / "later.toml"
    changes = {"interpolate": {"step_s": 60.0}, "windows": {"input_steps": 30}}
    edited_config(Path(SMOKE), later, changes)
    day = sample_dir() / "NYHarbor_2020_12_08.traj"
    frames = []
    for name, config in (("now", SMOKE), ("later", str(later))):
        out = tmp_path / f"{name}.parquet"
        _predict(
            ["--input", str(day), "--out", str(out), "--config", config, "--data-dir", str(data)]
        )
        frames.append(pl.read_parquet(out).sort("mmsi", "step"))
    assert frames[0].equals(frames[1])
    steps = (
        frames[1]
        .filter(pl.col("status") == "predicted")
        .group_by("mmsi")
        .agg(pl.col("ts").diff().dt.total_seconds().drop_nulls().unique().alias("gaps"))
    )
    assert steps["gaps"].explode().unique().to_list() == [120]  # the data's 2-minute step


def test_a_run_with_nothing_new_points_at_the_report_of_these_runs(trained, report, tmp_path):
    from flows.pipeline import pipeline_flow

    data, _ = trained
    decoy = tmp_path / "build" / "latest"  # another data dir's latest report: not this one's
    decoy.mkdir(parents=True)
    (decoy / "index.html").write_text("another data dir's report")
    outcome = pipeline_flow([], load_config(SMOKE), data, str(tmp_path / "build"))
    assert outcome["nothing_to_do"] and outcome["trained"] == 0
    assert outcome["report"] == str(report.resolve())
