"""A time split through the prepare flow: two months of the NY week, test on the newest."""

from datetime import datetime

import pytest

from flows.ingest import ingest_flow
from flows.prepare import prepare_flow
from tasks.config import load_config
from tasks.samples import bundled_sample_path
from tests.configs import edited_config
from tests.conftest import CONFIGS
from tests.flows.smoke import query
from tests.tiling import archive_as_noaa, write_month


@pytest.fixture(scope="module")
def two_months(tmp_path_factory):
    """The NY week as MarineCadastre files of November and December 2020 (same vessels)."""
    folder = tmp_path_factory.mktemp("months")
    week_file = str(bundled_sample_path())
    ingest_flow([week_file], load_config(CONFIGS / "smoke.toml"), folder / "scratch")
    week = archive_as_noaa(folder / "scratch")
    files = []
    for month in ("2020-11", "2020-12"):
        files.append(folder / f"{month}.zip")
        write_month(week, files[-1], month, week.height)
    return files


def test_train_on_the_earlier_month_and_test_on_the_newest(two_months, tmp_path):
    config_path = tmp_path / "time.toml"
    edited_config(CONFIGS / "smoke.toml", config_path, {"split": {"kind": "time"}})
    config = load_config(config_path)
    ingest_flow([str(p) for p in two_months], config, tmp_path / "data")
    outcome = prepare_flow(config, tmp_path / "data")
    assert outcome["status"] == "prepared" and set(outcome["vessels"]) == {
        "train",
        "validation",
        "test",
    }
    spans = query(
        tmp_path / "data",
        "select split, min(first_ts), max(last_ts), max(shared_vessels) from fct_split_summary "
        "group by split",
    )
    by_split = {split: (first, last, shared) for split, first, last, shared in spans}
    december = datetime(2020, 12, 1)
    for split in ("train", "validation"):
        first, last, _ = by_split[split]
        assert datetime(2020, 11, 1) <= first and last < december, split
    first, last, shared = by_split["test"]
    assert december <= first < last < datetime(2020, 12, 8)
    assert shared > 0  # the same vessels sail in both months: the report says so
    checks = query(
        tmp_path / "data",
        "select expectation, success, observed from quality_results where expectation in "
        "('check_splits_overlap_in_time', 'check_vessels_in_two_splits')",
    )
    assert sorted(checks) == [
        ("check_splits_overlap_in_time", True, "0"),
        ("check_vessels_in_two_splits", True, "0"),
    ]
