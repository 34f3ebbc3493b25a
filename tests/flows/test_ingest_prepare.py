"""The ingest and prepare flows end to end on real dumps, and a gate that stops the flow."""

import polars as pl
import pytest

from flows.ingest import ingest_flow
from flows.prepare import prepare_flow
from tasks.config import load_config
from tasks.prepare.quality.suites import GateFailed
from tests.conftest import CONFIGS
from tests.flows.smoke import query

DEMO = str(CONFIGS / "demo.toml")


def test_dma_dump_through_every_stage(dma_zip, tmp_path):
    ingest_flow([str(dma_zip)], load_config(DEMO), tmp_path)
    counts = {c.stage: c for c in prepare_flow(load_config(DEMO), tmp_path, "trips")["stages"]}
    assert counts["int_positions_clean"].rows_in == 102_667
    for stage in counts.values():
        assert stage.rows_in == stage.rows_out + sum(stage.removed.values())
    stored = query(
        tmp_path,
        "select stage, sum(rows_removed), any_value(rows_in), any_value(rows_out) "
        "from quality_counts group by 1",
    )
    assert all(rows_in == rows_out + removed for _, removed, rows_in, rows_out in stored)
    not_vessels = query(
        tmp_path,
        "select count(*) from int_positions_clean where mmsi < 201000000 or mmsi > 775999999",
    )
    assert not_vessels == [(0,)]
    assert query(
        tmp_path, "select count(*) - count(distinct (mmsi, ts)) from int_positions_clean"
    ) == [(0,)]
    assert counts["int_positions_clean"].removed["duplicate"] > 0
    gates = query(
        tmp_path, "select gate, bool_and(success) from quality_results group by 1 order by 1"
    )
    assert gates == [("int_positions_clean", True), ("int_trips", True), ("stg_positions", True)]


def test_bundled_week_yields_trips(ny_week, tmp_path):
    ingest_flow([str(ny_week)], load_config(DEMO), tmp_path)
    prepare_flow(load_config(DEMO), tmp_path, "trips")
    vessels, trips, max_gap = query(
        tmp_path, "select count(distinct mmsi), count(*), max(max_gap_s) from fct_trips"
    )[0]
    assert vessels > 30 and trips > vessels and max_gap <= 3600


def test_failed_gate_stops_before_the_next_stage(dma_zip, tmp_path):
    ingest_flow([str(dma_zip)], load_config(DEMO), tmp_path)
    part = next((tmp_path / "archive").rglob("*.parquet"))
    frame = pl.read_parquet(part, hive_partitioning=False)
    frame.with_columns(
        pl.when(pl.col("mmsi") == 314216000).then(None).otherwise(pl.col("lat")).alias("lat")
    ).write_parquet(part)
    with pytest.raises(GateFailed, match=r"'stg_positions'.*\n.*not_be_null on column 'lat'"):
        prepare_flow(load_config(DEMO), tmp_path)
    assert query(
        tmp_path, "select count(*) from duckdb_tables() where table_name = 'int_positions_clean'"
    ) == [(0,)]
    assert query(tmp_path, "select gate, bool_and(success) from quality_results group by 1") == [
        ("stg_positions", False)
    ]


def table_digest(data_dir, table):
    return query(data_dir, f"select count(*), sum(hash(columns(*))) from {table}")


def test_the_same_file_twice_gives_identical_tables(dma_zip, tmp_path):
    ingest_flow([str(dma_zip)], load_config(DEMO), tmp_path)
    prepare_flow(load_config(DEMO), tmp_path, "trips")
    tables = ("stg_positions", "int_positions_clean", "int_tracks", "int_trips", "fct_trips")
    before = {t: table_digest(tmp_path, t) for t in tables}
    results = ingest_flow([str(dma_zip)], load_config(DEMO), tmp_path)
    assert [r.status for r in results] == ["skipped"]
    prepare_flow(load_config(DEMO), tmp_path, "trips")
    assert {t: table_digest(tmp_path, t) for t in tables} == before
