"""Dumps as people re-export them, one clear account per ingest call, SIGINT, odd paths."""

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import duckdb
import pandas as pd
import polars as pl
import pytest
from typer.testing import CliRunner

from flows.cli import app
from tasks.config import load_config
from tasks.ingest.files import ingest_file
from tasks.samples import sample_dir
from tests.conftest import require_shared

CLI = Path(sys.executable).with_name("vessel-pinn")
NOAA_HOUR = "NYHarbor_2020_06_30_first_hour.csv"  # the `noaa_hour` fixture's file


def ingest_cli(*args):
    return CliRunner().invoke(app, ["ingest", *map(str, args)])


def archived(data: Path) -> pl.DataFrame:
    """Every stored position, in a fixed order."""
    files = [str(p) for p in sorted((data / "archive").glob("month=*/*.parquet"))]
    columns = "mmsi, ts, lat, lon, sog_kn, cog_deg, heading_deg, ship_type"
    sql = f"select {columns} from read_parquet($f) order by mmsi, ts, lat, lon"
    return pl.from_arrow(duckdb.sql(sql, params={"f": files}).to_arrow_table())


@pytest.fixture(scope="module")
def original(tmp_path_factory):
    """The real NOAA hour as ingested from its own file."""
    data = tmp_path_factory.mktemp("original") / "data"
    ingest_file(sample_dir() / NOAA_HOUR, data, load_config(None).ingest, {})
    return archived(data)


def test_a_pandas_re_export_with_spaces_na_and_a_row_index_reads_as_the_original(
    noaa_hour, original, tmp_path
):
    frame = pd.read_csv(noaa_hour)
    frame["BaseDateTime"] = frame["BaseDateTime"].str.replace("T", " ")  # as pandas and R write
    frame.loc[frame.index[::7], "Heading"] = float("nan")
    path = tmp_path / "AIS_2020_06_30_reexported.csv"
    frame.to_csv(path, na_rep="NA")  # with its unnamed row index, first
    text = path.read_text()
    assert text.startswith(",BaseDateTime,") and ",NA," in text
    path.write_text(text.replace(",NA,", ",NaN,", 50))  # a few as `NaN`, as other tools write
    result = ingest_file(path, tmp_path / "data", load_config(None).ingest, {})
    assert result.rows_written == original.height
    assert "first column '' has no name" in result.warning
    stored = archived(tmp_path / "data")
    keys = ["mmsi", "ts", "lat", "lon", "sog_kn", "cog_deg", "ship_type"]
    assert stored.select(keys).equals(original.select(keys))  # not a second shifted
    assert stored["heading_deg"].null_count() >= len(frame.index[::7])
    assert stored["heading_deg"].is_nan().sum() == 0


def test_a_declared_source_reads_iso_8601_with_z_and_offsets_as_utc(noaa_hour, original, tmp_path):
    rows = pl.read_csv(noaa_hour, infer_schema=False).with_row_index("i")
    utc = pl.col("BaseDateTime").str.strptime(pl.Datetime, "%Y-%m-%dT%H:%M:%S")
    berlin = (utc + pl.duration(hours=2)).dt.strftime("%Y-%m-%d %H:%M:%S+02:00")
    rows = rows.with_columns(
        pl.when(pl.col("i") % 2 == 0).then(pl.col("BaseDateTime") + "Z").otherwise(berlin)
    ).drop("i")
    path = tmp_path / "mine.csv"
    rows.write_csv(path)
    config = tmp_path / "mine.toml"
    config.write_text(
        "[sources.mine]\ncolumns = { mmsi = 'MMSI', ts = 'BaseDateTime', lat = 'LAT', "
        "lon = 'LON', sog = 'SOG', cog = 'COG', heading = 'Heading', ship_type = 'VesselType' }\n"
    )
    settings = load_config(config)
    result = ingest_file(path, tmp_path / "data", settings.ingest, settings.sources)
    assert result.source == "mine" and result.rows_written == original.height
    assert archived(tmp_path / "data")["ts"].equals(original["ts"])


def test_two_files_one_refused_are_each_accounted_for_and_exit_1(noaa_hour, tmp_path):
    bad = tmp_path / "AIS_2020_06_30_header_only.csv"
    bad.write_text(noaa_hour.read_text().splitlines()[0] + "\n")
    result = ingest_cli(noaa_hour, bad, "--data-dir", tmp_path / "data")
    assert result.exit_code == 1, result.output
    lines = result.output.splitlines()
    assert any(line.strip().startswith("ingested") and noaa_hour.name in line for line in lines)
    assert any(line.strip().startswith("refused") and bad.name in line for line in lines)
    stored = pl.read_csv(noaa_hour).height
    assert lines[-1] == f"stored 1 of 2 files, {stored:,} rows; refused 1"
    assert archived(tmp_path / "data").height == stored  # the good one stays stored


def test_a_file_of_the_data_dirs_own_archive_is_refused(noaa_hour, tmp_path):
    data = tmp_path / "data"
    assert ingest_cli(noaa_hour, "--data-dir", data).exit_code == 0
    own = next((data / "archive").glob("month=*/*.parquet"))
    result = ingest_cli(own, "--data-dir", data)
    assert result.exit_code == 1 and "inside the data dir" in result.output, result.output
    assert archived(data).height == pl.read_csv(noaa_hour).height  # not doubled


def test_a_fifo_is_not_a_regular_file(tmp_path):
    fifo = tmp_path / "dump.csv"
    os.mkfifo(fifo)
    result = ingest_cli(fifo, "--data-dir", tmp_path / "data")
    assert result.exit_code == 1
    assert f"{fifo}: not a regular file (a fifo)" in result.output, result.output


def test_sigint_stops_a_real_ingest_at_the_next_chunk_storing_nothing(noaa_hour, tmp_path):
    gulf = require_shared("marinecadastre/AIS_2020_01_01_gulf.zip")
    data = tmp_path / "data"
    args = [CLI, "ingest", noaa_hour, gulf, "--data-dir", data]
    process = subprocess.Popen(args, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 120
    while not list((data / "tmp").glob("ingest-*")) or not list(data.glob("archive/*/*")):
        assert process.poll() is None and time.monotonic() < deadline, process.communicate()
        time.sleep(0.1)  # the hour is stored; the Gulf day (1.9 M rows) is being read
    process.send_signal(signal.SIGINT)
    out, err = process.communicate(timeout=60)
    assert process.returncode == 130, out + err
    assert f"interrupted: {gulf}: interrupted (SIGINT)" in err
    assert "stored 1 of 2 files" in out
    assert archived(data).height == pl.read_csv(noaa_hour).height  # the hour only
    assert not list((data / "tmp").glob("ingest-*/*")) and not list(data.glob("archive/*/*.tmp"))
