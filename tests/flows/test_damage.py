"""Damage is named, not "unexpected": `verify` against the manifest, and the commands' one line."""

import shutil

import polars as pl
import pytest
from typer.testing import CliRunner

from flows.cli import app
from tasks.config import load_config
from tasks.ingest.files import ingest_file


def cli(*args):
    return CliRunner().invoke(app, [*map(str, args)])


@pytest.fixture
def stored(noaa_hour, tmp_path):
    """A data dir holding the real NOAA hour, and its one archive file."""
    data = tmp_path / "data"
    ingest_file(noaa_hour, data, load_config(None).ingest, {})
    return data, next((data / "archive").glob("month=*/*.parquet"))


def problems(result):
    return [line for line in result.output.splitlines() if line.startswith("problem: ")]


def test_a_sound_data_dir_verifies_with_no_problems_and_verify_changes_nothing(stored):
    data, archive_file = stored
    before = {p: p.stat().st_mtime_ns for p in data.rglob("*") if p.is_file()}
    result = cli("verify", "--data-dir", data)
    assert result.exit_code == 0, result.output
    assert result.output.splitlines()[-1].endswith(": no problems")
    assert {p: p.stat().st_mtime_ns for p in data.rglob("*") if p.is_file()} == before


@pytest.mark.parametrize(
    ("damage", "named"),
    [
        (lambda f: f.unlink(), "missing"),
        (lambda f: f.write_bytes(f.read_bytes()[: f.stat().st_size // 2]), "truncated"),
        (lambda f: f.write_bytes(bytes([f.read_bytes()[0] ^ 1]) + f.read_bytes()[1:]), "altered"),
    ],
    ids=["deleted", "truncated", "altered"],
)
def test_a_damaged_archive_file_is_named_against_the_manifest(stored, noaa_hour, damage, named):
    data, archive_file = stored
    damage(archive_file)
    result = cli("verify", "--data-dir", data)
    assert result.exit_code == 1
    (first, *_) = problems(result)
    assert first.startswith(f"problem: {archive_file}: ") and named in first, result.output
    assert str(noaa_hour) in first and "--replace" in first


def test_a_deleted_archive_file_under_a_stage_is_one_line_pointing_to_verify(stored):
    data, archive_file = stored
    archive_file.unlink()
    result = cli("prepare", "--data-dir", data)
    assert result.exit_code == 1
    errors = [line for line in result.output.splitlines() if line.startswith("error: ")]
    assert len(errors) == 1 and "vessel-pinn verify" in errors[0], result.output
    assert "unexpected" not in result.output


def test_a_truncated_warehouse_is_named_by_verify_and_by_every_command(stored, tmp_path):
    data, _ = stored
    warehouse_file = data / "warehouse.duckdb"
    kept = tmp_path / "kept.duckdb"
    shutil.copyfile(warehouse_file, kept)
    with warehouse_file.open("r+b") as handle:
        handle.truncate(100_000)
    result = cli("verify", "--data-dir", data)
    assert result.exit_code == 1
    assert problems(result)[0].startswith(f"problem: {warehouse_file}: ")
    assert "damaged or truncated" in problems(result)[0]
    for command in (["status"], ["sql", "select 1"], ["prepare"]):
        done = cli(*command, "--data-dir", data)
        assert done.exit_code == 1 and "unexpected" not in done.output, done.output
        assert "damaged or truncated" in done.output


def test_a_parquet_input_with_a_damaged_middle_is_refused_in_one_line(noaa_hour, tmp_path):
    dump = tmp_path / "AIS_2020_06_30.parquet"
    pl.read_csv(noaa_hour, infer_schema=False).write_parquet(dump, compression="uncompressed")
    raw = bytearray(dump.read_bytes())
    middle = len(raw) // 2
    raw[middle : middle + 64] = bytes(range(64))
    dump.write_bytes(bytes(raw))
    result = cli("ingest", dump, "--data-dir", tmp_path / "data")
    assert result.exit_code == 1, result.output
    assert "unexpected" not in result.output and str(dump) in result.output
