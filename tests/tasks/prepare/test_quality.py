"""Gates: GX suites and exact DuckDB checks pass on clean tables and name what breaks."""

import json
from datetime import datetime

import polars as pl
import pytest

from tasks.cleaning import sql_stages
from tasks.config import CleanConfig, Config, QualityConfig
from tasks.dataset.files import TRIP_POINTS_FILE
from tasks.prepare.quality import gates, suites
from tasks.prepare.trip_points import trip_cache
from tests.rows import clean, row

CLEAN = CleanConfig(ship_types="all", min_points=3)
PARAMS = gates.gate_params(Config(clean=CLEAN))


def validate_table(con, gate):
    return suites.validate(con, gates.GATES[gate](con, PARAMS), QualityConfig())


@pytest.fixture
def built(con):
    clean(con, [row(minutes=m) for m in range(5)], min_points=3)
    sql_stages.build_trips(con, CLEAN)
    return con


def test_gates_pass_on_clean_tables(built, tmp_path):
    for gate in ("stg_positions", "int_positions_clean", "int_trips"):
        result = validate_table(built, gate)
        assert result.success, suites.describe_failure(result)
        assert result.rows_validated == 5 and not result.sampled


def test_broken_table_fails_with_the_expectation_named(built, tmp_path):
    built.execute(
        "update int_positions_clean set cog_deg = 400 "
        "where ts = (select min(ts) from int_positions_clean)"
    )
    built.execute("insert into int_positions_clean select * from int_positions_clean limit 1")
    result = validate_table(built, "int_positions_clean")
    assert not result.success
    failed = {(c.expectation, c.column) for c in result.failures()}
    assert failed == {
        ("expect_column_values_to_be_between", "cog_deg"),
        ("check_duplicate_positions", None),
    }
    message = suites.describe_failure(result)
    assert "int_positions_clean" in message and "cog_deg" in message
    suites.store_result(built, result, tmp_path)
    stored = built.execute(
        "select count(*), bool_or(success), bool_and(gate_success) from quality_results"
    ).fetchall()
    assert stored == [(len(result.checks), True, False)]
    assert (tmp_path / "quality" / "int_positions_clean.json").exists()


def test_large_tables_are_sampled_deterministically(con):
    clean(con, [row(minutes=m) for m in range(1500)])
    config = QualityConfig(max_rows=1000, seed=3)
    first, total, sampled = suites.sample_frame(con, "int_positions_clean", config)
    again, _, _ = suites.sample_frame(con, "int_positions_clean", config)
    assert (len(first), total, sampled) == (1000, 1500, True)
    assert first["ts"].tolist() == again["ts"].tolist()
    other, _, _ = suites.sample_frame(
        con, "int_positions_clean", QualityConfig(max_rows=1000, seed=4)
    )
    assert set(other["ts"]) != set(first["ts"])
    narrow, _, _ = suites.sample_frame(con, "int_positions_clean", config, columns=("ts", "lat"))
    assert list(narrow.columns) == ["ts", "lat"]
    assert narrow["ts"].tolist() == first["ts"].tolist()  # the same rows, fewer columns


def test_a_gate_reads_the_sample_keys_and_the_columns_its_suite_names(built):
    spec = gates.GATES["int_trips"](built, PARAMS)
    columns = suites.checked_columns(spec.expectations, spec.sample_keys)
    assert columns[:2] == ("mmsi", "ts") and {"trip_id", "gap_s", "cog_deg"} <= set(columns)
    assert "source_file" not in columns


def test_trip_gap_check_recomputes_from_timestamps(built):
    built.execute(
        "update int_positions_clean set ts = ts + interval 3 hour "
        "where ts = (select max(ts) from int_positions_clean)"
    )
    result = validate_table(built, "int_trips")
    assert [c.expectation for c in result.failures()] == ["check_trip_gaps"]


def test_float32_columns_are_checked_as_float64_unless_their_type_is_checked():
    import great_expectations.expectations as gxe
    import numpy as np
    import pandas as pd

    frame = pd.DataFrame({"lat": np.float32([0.5, 1.5]), "sog": np.float32([0.25, 2.5])})

    def between(column):
        return gxe.ExpectColumnValuesToBeBetween(column=column, min_value=0, max_value=1)

    typed = gxe.ExpectColumnValuesToBeInTypeList(column="lat", type_list=["float64"])
    checks = suites._run_suite("widened", frame, [between("lat"), between("sog"), typed])
    outcome = {(c.expectation, c.column): (c.success, c.unexpected_count) for c in checks}
    assert outcome[("expect_column_values_to_be_between", "sog")] == (False, 1)
    assert outcome[("expect_column_values_to_be_between", "lat")] == (False, 1)
    assert outcome[("expect_column_values_to_be_in_type_list", "lat")][0] is False
    assert frame.dtypes.tolist() == [np.float32, np.float32]  # the caller's frame is untouched


def test_a_column_the_suite_names_that_is_missing_fails_the_gate(built):
    without = built.sql("select * exclude (source_file) from stg_positions").to_arrow_table()
    built.execute("drop table stg_positions")
    built.from_arrow(without).create("stg_positions")
    result = validate_table(built, "stg_positions")
    failed = [(c.expectation, c.column) for c in result.failures()]
    assert failed == [("expect_column_to_exist", "source_file")]


def staged_trip_points(staging, broken_trip=None):
    """Two trips of ten points two minutes apart; `broken_trip` gets a NaN speed."""
    rows = []
    for trip in (1, 2):
        for i in range(10):
            sog = float("nan") if trip == broken_trip and i == 3 else 5.0
            rows.append(
                {"segment_id": trip, "ts": datetime(2020, 1, 1, trip, 2 * i), "lat": 29.0}
                | {"lon": -90.0 + 0.01 * i, "sog_mps": sog, "cog_deg": 90.0}
                | {"accel_mps2": 0.0, "cog_rate_dps": 0.0}
            )
    staging.mkdir(parents=True, exist_ok=True)
    pl.DataFrame(rows).write_parquet(staging / TRIP_POINTS_FILE)


def cached_trips(cache, checked):
    """A trip cache naming trip 1 in part A and trip 2 in part B; `checked`: parts passed."""
    index = {"trip_id": [1, 2], "n_points": [10, 10], "digest": [7, 8], "outcome": ["kept"] * 2}
    trip_cache.write_index(cache, pl.DataFrame(index | {"part": ["A", "B"]}))
    (cache / trip_cache.CHECKED_FILE).unlink(missing_ok=True)
    if checked is not None:
        (cache / trip_cache.CHECKED_FILE).write_text(json.dumps(checked))


def trip_points_gate(con, staging, cache):
    spec = gates.GATES["fct_trip_points"](con, PARAMS | {"staging": staging, "trip_cache": cache})
    return spec, suites.validate(con, spec, QualityConfig())


def test_the_trip_points_gate_checks_the_trips_of_parts_it_has_not_passed(con, tmp_path):
    staging, cache = tmp_path / "staging", tmp_path / "cache"
    staged_trip_points(staging, broken_trip=1)  # trip 1 is broken, but its part passed before
    cached_trips(cache, checked=["A"])
    spec, result = trip_points_gate(con, staging, cache)
    assert result.success and result.rows_total == 10  # trip 2 alone
    assert spec.scope == "the trips not passed before: 1"
    spec.on_pass(con)
    assert json.loads((cache / trip_cache.CHECKED_FILE).read_text()) == ["A", "B"]
    cached_trips(cache, checked=None)  # no part passed: every row is checked
    spec, result = trip_points_gate(con, staging, cache)
    assert not result.success and result.rows_total == 20 and spec.scope == suites.ALL_ROWS
    staged_trip_points(staging, broken_trip=2)
    cached_trips(cache, checked=["A"])
    spec, result = trip_points_gate(con, staging, cache)
    failed = {c.expectation for c in result.failures()}
    assert "check_non_finite_points" in failed and not result.success  # nothing is marked
    assert json.loads((cache / trip_cache.CHECKED_FILE).read_text()) == ["A"]
