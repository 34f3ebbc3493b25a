"""The command line as a user types it: ingest twice, prepare, read-only SQL, clear errors."""

import json

import pytest
from typer.testing import CliRunner

from flows.cli import app
from tests.conftest import CONFIGS

runner = CliRunner()
DEMO = str(CONFIGS / "demo.toml")


def invoke(*args):
    return runner.invoke(app, [str(a) for a in args])


def test_ingest_twice_then_count_then_prepare(dma_zip, tmp_path):
    for _ in range(2):
        result = invoke("ingest", dma_zip, "--data-dir", tmp_path, "--config", DEMO)
        assert result.exit_code == 0, result.output
    assert "skipped" in result.output
    counted = invoke(
        "sql", "select count(*) as n from stg_positions", "--data-dir", tmp_path, "--format", "json"
    )
    assert json.loads(counted.output) == [{"n": 102_667}]
    prepared = invoke("prepare", "--until", "trips", "--data-dir", tmp_path, "--config", DEMO)
    assert prepared.exit_code == 0, prepared.output
    assert "int_trips" in prepared.output
    dupes = invoke(
        "sql",
        "select count(*) - count(distinct (mmsi, ts)) from int_positions_clean",
        "--data-dir",
        tmp_path,
        "--format",
        "csv",
    )
    assert dupes.output.strip().splitlines()[-1] == "0"


def test_sql_is_read_only(dma_zip, tmp_path):
    invoke("ingest", dma_zip, "--data-dir", tmp_path, "--config", DEMO)
    result = invoke("sql", "drop table ingest_manifest", "--data-dir", tmp_path)
    assert result.exit_code == 1 and "read-only" in result.output.lower()


def test_bad_input_exits_non_zero_naming_the_file(tmp_path):
    missing = tmp_path / "nope.csv"
    result = invoke("ingest", missing, "--data-dir", tmp_path / "d", "--config", DEMO)
    assert result.exit_code == 1 and "nope.csv" in result.output


def test_bad_config_names_the_key(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text("[clean]\nmin_pints = 3\n")
    result = invoke("prepare", "--data-dir", tmp_path, "--config", bad)
    assert result.exit_code == 1 and "clean.min_pints" in result.output


@pytest.mark.parametrize("command", [["status"], ["train", "--plan"], ["sql", "select 1"]])
def test_a_non_finite_setting_is_one_line_before_any_work(tmp_path, command):
    bad = tmp_path / "nan.toml"
    bad.write_text("[grid]\nlambdas = [0.1, nan]\n")
    result = invoke(*command, "--data-dir", tmp_path / "data", "--config", bad)
    lines = result.stderr.strip().splitlines()
    assert result.exit_code == 1 and len(lines) == 1, result.output
    assert "grid.lambdas.1: Input should be a finite number" in lines[0]
    assert not (tmp_path / "data").exists()


def test_truncated_zip_exits_non_zero_and_keeps_the_archive(dma_zip, tmp_path):
    data = tmp_path / "data"
    assert invoke("ingest", dma_zip, "--data-dir", data, "--config", DEMO).exit_code == 0
    before = sorted(p.name for p in data.rglob("*.parquet"))
    truncated = tmp_path / "aisdk-2022-11-02.zip"
    truncated.write_bytes(dma_zip.read_bytes()[:500_000])
    result = invoke("ingest", truncated, "--data-dir", data, "--config", DEMO)
    assert result.exit_code == 1 and "aisdk-2022-11-02.zip" in result.output
    assert sorted(p.name for p in data.rglob("*.parquet")) == before


def test_ingest_help_names_declared_sources():
    result = runner.invoke(app, ["ingest", "--help"])
    text = " ".join(result.output.replace("│", " ").split())  # unwrap rich's help box
    assert result.exit_code == 0
    assert "or a name declared under [sources.NAME] in the config" in text


def test_sql_writes_nested_values_in_every_format_and_refuses_bad_queries(noaa_hour, tmp_path):
    import json

    invoke("ingest", noaa_hour, "--data-dir", tmp_path, "--config", DEMO)
    query = "select months, {'a': 1, 'b': 'x'} as s, map {'k': 2} as m from ingest_manifest"
    csv = invoke("sql", query, "--format", "csv", "--data-dir", tmp_path)
    assert csv.exit_code == 0, csv.output
    assert csv.output.splitlines()[1] == '"[""2020-06""]","{""a"":1,""b"":""x""}","{""k"":2}"'
    as_json = invoke("sql", query, "--format", "json", "--data-dir", tmp_path)
    assert json.loads(as_json.output) == [
        {"months": ["2020-06"], "s": {"a": 1, "b": "x"}, "m": {"k": 2}}
    ]
    empty = invoke("sql", "  ", "--data-dir", tmp_path)
    assert empty.exit_code == 1 and "an empty query" in empty.output
    failing = invoke("sql", "select 'x'::int", "--data-dir", tmp_path)
    assert failing.exit_code == 1 and failing.output.count("error:") == 1
    assert "Traceback" not in failing.output
