"""Three months prepared one at a time give exactly what one prepare of all three gives."""

from datetime import datetime
from pathlib import Path

import numpy as np
import polars as pl
import pytest

from flows.ingest import ingest_flow
from flows.prepare import prepare_flow
from tasks import warehouse
from tasks.cleaning.sql_stages import build_clean_months, clean_params
from tasks.config import load_config
from tasks.dataset.version import data_version, month_versions, shaping_settings
from tasks.inspect.status import describe_status
from tasks.samples import bundled_sample_path
from tasks.train.grid import expand_grid
from tests.configs import edited_config
from tests.conftest import CONFIGS
from tests.flows.smoke import query
from tests.tiling import archive_as_noaa, read_noaa, shifted, write_shifted

pytestmark = pytest.mark.slow  # prepares months again and again: tens of seconds each

SMOKE = CONFIGS / "smoke.toml"
# The NY week (Dec 1–7) moved to Oct 25–31, and moved to Nov 28 – Dec 4 and cut at midnight
# into a November and a December file: the trips under way at the cut cross into the last month.
DECEMBER = datetime(2020, 12, 1)
MONTHS = {
    "2020-10": (-37, pl.lit(True)),
    "2020-11": (-3, pl.col("BaseDateTime") < DECEMBER),
    "2020-12": (-3, pl.col("BaseDateTime") >= DECEMBER),
}
FCT_TABLES = ("fct_trips", "fct_segments", "fct_windows", "fct_split_summary")


@pytest.fixture(scope="module")
def months(tmp_path_factory):
    folder = tmp_path_factory.mktemp("three-months")
    ingest_flow([str(bundled_sample_path())], load_config(SMOKE), folder / "scratch")
    week = archive_as_noaa(folder / "scratch")
    files = []
    for month, (days, keep) in MONTHS.items():
        part = shifted(week, days, 0).filter(keep)
        files.append(write_shifted(part, folder / f"{month}.zip", 0))
    return files


def prepared_contents(data, version):
    folder = data / "prepared" / version
    tables = {p.name: pl.read_parquet(p) for p in folder.glob("*.parquet")}
    fitted = {name: (folder / name).read_text() for name in ("scaler.json", "target_stats.json")}
    return tables | {p.name: np.load(p) for p in folder.glob("*.npy")} | fitted


SAME = {".npy": np.array_equal, ".json": str.__eq__, ".parquet": pl.DataFrame.equals}


def assert_same_contents(expected: dict, got: dict) -> None:
    """Every prepared file of `expected` is in `got`, the same to the bit."""
    for name, content in expected.items():
        assert SAME[Path(name).suffix](content, got[name]), name


def fct_rows(data):
    return {name: query(data, f"select * from {name} order by all") for name in FCT_TABLES}


GATED = ("stg_positions", "int_positions_clean", "int_trips", "fct_trip_points")


def gate_scopes(data):
    rows = query(data, "select distinct gate, scope, rows_total from quality_results")
    return {gate: (scope, total) for gate, scope, total in rows if gate in GATED}


def month_states(data, config):
    with warehouse.connect(data, read_only=True) as con:
        text = describe_status(con, data, config, data / "build", expand_grid)
    lines = [line.strip() for line in text.splitlines() if "file(s)" in line]
    return {line.split(":")[0]: line.rsplit(", ", 1)[1] for line in lines}


def test_three_months_one_at_a_time_equal_one_prepare_of_all(months, tmp_path):
    config = load_config(SMOKE)
    one_by_one, at_once = tmp_path / "one-by-one", tmp_path / "at-once"
    outcomes, states = [], []
    for month in months:
        ingest_flow([str(month)], config, one_by_one)
        states.append(month_states(one_by_one, config))
        outcomes.append(prepare_flow(config, one_by_one))
    assert states[-1] == {"2020-10": "prepared", "2020-11": "prepared", "2020-12": "not prepared"}
    assert set(month_states(one_by_one, config).values()) == {"prepared"}
    ingest_flow([str(m) for m in months], config, at_once)
    full = prepare_flow(config, at_once)
    first, second, third = (o["trips"] for o in outcomes)
    assert first["cached"] == 0 and second["cached"] == first["interpolated"] > 0
    crossing = second["interpolated"] + second["cached"] - third["cached"]
    assert 0 < crossing < third["interpolated"] < full["trips"]["interpolated"]
    assert full["trips"]["cached"] == 0 and full["trips"]["cleaned_months"] is None
    cleaned = [o["trips"]["cleaned_months"] for o in outcomes]
    assert cleaned == [None, ["2020-11"], ["2020-12"]]  # the later months alone were cleaned
    assert outcomes[-1]["data_version"] == full["data_version"]
    incremental = prepared_contents(one_by_one, full["data_version"])
    complete = prepared_contents(at_once, full["data_version"])
    assert sorted(incremental) == sorted(complete) and len(complete) >= 9
    assert_same_contents(complete, incremental)
    assert fct_rows(one_by_one) == fct_rows(at_once)
    assert {gate: scope for gate, (scope, _) in gate_scopes(at_once).items()} == dict.fromkeys(
        GATED, "all rows"
    )
    scoped = gate_scopes(one_by_one)  # the earlier months passed these gates before
    december = query(one_by_one, "select count(*) from stg_positions where month = '2020-12'")
    assert scoped["stg_positions"] == ("the months cleaned now: 2020-12", december[0][0])
    assert scoped["int_positions_clean"][0] == "the months not yet checked: 2020-12"
    assert scoped["int_trips"][0] == "all rows"
    trip_points = scoped["fct_trip_points"]  # December's trips and those crossing into it
    assert trip_points[0].startswith("the trips not passed before: ")
    assert 0 < trip_points[1] < gate_scopes(at_once)["fct_trip_points"][1]
    assert [s.removed for s in outcomes[-1]["stages"]] == [s.removed for s in full["stages"]]


def test_a_late_month_is_cleaned_from_its_batch_on_and_equals_one_prepare_of_all(months, tmp_path):
    config, late, at_once = load_config(SMOKE), tmp_path / "late", tmp_path / "at-once"
    october, november, december = months
    outcomes = []
    for month in (october, december, november):
        ingest_flow([str(month)], config, late)
        outcomes.append(prepare_flow(config, late))
        if month == october:  # as a warehouse cleaned before batches were kept
            with warehouse.connect(late) as con:
                con.execute("drop table clean_batches")
    cleaned = [o["trips"]["cleaned_months"] for o in outcomes]
    assert cleaned == [None, ["2020-12"], ["2020-11", "2020-12"]]
    batches = "select distinct first_month, last_month from clean_batches order by all"
    assert query(late, batches) == [("2020-10", "2020-10"), ("2020-11", "2020-12")]
    ingest_flow([str(m) for m in months], config, at_once)
    full = prepare_flow(config, at_once)
    assert outcomes[-1]["data_version"] == full["data_version"]
    clean = "select * from int_positions_clean order by mmsi, ts"
    assert query(late, clean) == query(at_once, clean)
    assert [s.removed for s in outcomes[-1]["stages"]] == [s.removed for s in full["stages"]]
    assert fct_rows(late) == fct_rows(at_once)
    incremental = prepared_contents(late, full["data_version"])
    assert_same_contents(prepared_contents(at_once, full["data_version"]), incremental)


def clean_rows(data, month):
    sql = f"select count(*) from int_positions_clean where strftime(ts, '%Y-%m') = '{month}'"
    return query(data, sql)[0][0]


def test_a_killed_prepare_s_months_are_checked_next_and_a_second_file_makes_a_month_stale(
    months, tmp_path
):
    config, data = load_config(SMOKE), tmp_path / "data"
    ingest_flow([str(months[0])], config, data)
    prepare_flow(config, data)
    ingest_flow([str(months[1])], config, data)
    with warehouse.connect(data) as con:  # a prepare killed between cleaning and its gate
        _, cleaned = build_clean_months(con, clean_params(config.clean, dict(config.sources)))
    assert cleaned == ["2020-11"]
    before = prepare_flow(config, data)
    assert before["trips"]["cleaned_months"] == []
    november = ("the months not yet checked: 2020-11", clean_rows(data, "2020-11"))
    assert gate_scopes(data)["int_positions_clean"] == november and november[1] > 0
    longer = config.windows.model_copy(update={"input_steps": config.windows.input_steps + 1})
    again = prepare_flow(config.model_copy(update={"windows": longer}), data)
    assert again["trips"]["cleaned_months"] == [] and again["trips"]["interpolated"] == 0
    assert gate_scopes(data)["stg_positions"] == ("the months cleaned now: none", 0)
    assert gate_scopes(data)["int_positions_clean"] == ("the months not yet checked: none", 0)
    with warehouse.connect(data, read_only=True) as con:
        old = month_versions(con)
    other_ships = shifted(read_noaa(months[1]).head(2_000), 0, 1)  # the same days, new MMSIs
    ingest_flow([str(write_shifted(other_ships, tmp_path / "extra.zip", 0))], config, data)
    with warehouse.connect(data, read_only=True) as con:
        new = month_versions(con)
        version = data_version(con, shaping_settings(config))
    assert new["2020-10"] == old["2020-10"] and new["2020-11"] != old["2020-11"]
    assert version != before["data_version"]
    assert month_states(data, config) == {
        "2020-10": "prepared",
        "2020-11": "stale: its files changed since the last prepare",
    }
    assert prepare_flow(config, data)["trips"]["cleaned_months"] == ["2020-11"]  # its batch


def part_months(data):
    parts = (data / "cache" / "prior_parts").glob("*/part-*.parquet")
    return sorted("-".join(p.name.split("-")[1:3]) for p in parts)


def test_a_time_split_prepared_month_by_month_equals_one_prepare_of_all(months, tmp_path):
    path = tmp_path / "time.toml"
    edited_config(SMOKE, path, {"split": {"kind": "time"}})  # validation: a fifth of the vessels
    config, one_by_one, at_once = load_config(path), tmp_path / "one-by-one", tmp_path / "at-once"
    ingest_flow([str(months[0])], config, one_by_one)
    with pytest.raises(warehouse.StageError, match="needs more than"):
        prepare_flow(config, one_by_one)  # one month cannot be split by time
    ingest_flow([str(months[1])], config, one_by_one)
    november = prepare_flow(config, one_by_one)
    assert part_months(one_by_one) == ["2020-10"]  # the test month is in no part of the prior
    ingest_flow([str(months[2])], config, one_by_one)
    december = prepare_flow(config, one_by_one)
    assert november["data_version"] != december["data_version"]
    assert part_months(one_by_one) == ["2020-10", "2020-11"]  # November joined the training
    ingest_flow([str(m) for m in months], config, at_once)
    full = prepare_flow(config, at_once)
    assert december["data_version"] == full["data_version"]
    incremental = prepared_contents(one_by_one, full["data_version"])
    complete = prepared_contents(at_once, full["data_version"])
    assert sorted(incremental) == sorted(complete) and "traffic_cells.parquet" in complete
    assert_same_contents(complete, incremental)
    assert fct_rows(one_by_one) == fct_rows(at_once)
    split = query(at_once, "select split, count(*) from fct_segments group by all order by all")
    assert {name for name, _ in split} == {"train", "validation", "test"}
    crossing = "select count(*) from fct_segments where start_ts < '2020-12-01' and split = 'test'"
    assert query(at_once, crossing) == [(0,)]  # a trip across the boundary trains, cut there
