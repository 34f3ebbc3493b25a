"""Monthly dumps in local time: each file's last hours spill into the next UTC month, and that
sliver is marked partial and never becomes the test month of a time split."""

from datetime import datetime, timedelta

import polars as pl
import pytest

from flows.ingest import ingest_flow
from flows.prepare import prepare_flow
from tasks import warehouse
from tasks.config import SourceMapping, load_config
from tasks.dataset.facts import current_facts
from tasks.dataset.version import current_version
from tasks.inspect.status import status_text
from tasks.report.verdict import period_tested
from tasks.samples import bundled_sample_path
from tasks.train.grid import expand_grid
from tests.configs import edited_config
from tests.conftest import CONFIGS
from tests.flows.smoke import query
from tests.tiling import NOAA_COLUMNS, TIME_FORMAT, archive_as_noaa, shifted

ZONE = "America/New_York"
LOCAL = {  # the declared source: MarineCadastre columns, times on New York's clocks
    "columns": {"mmsi": "MMSI", "ts": "BaseDateTime", "lat": "LAT", "lon": "LON"}
    | {"sog": "SOG", "cog": "COG"},
    "timestamp_format": TIME_FORMAT,
    "timezone": ZONE,
}
DAYS = 3  # of the real NY week in each copy: one at the start of a month, one at its end


def local_month(days: pl.DataFrame, path, first_day: datetime, last_day: datetime) -> None:
    """A dump of one local month: the days from its first day, and again up to its last."""
    start = days["BaseDateTime"].min().replace(hour=0, minute=0, second=0)
    at_end = last_day - timedelta(days=DAYS - 1)
    parts = [shifted(days, (day - start).days, 0) for day in (first_day, at_end)]
    pl.concat(parts).select(NOAA_COLUMNS).write_csv(path, datetime_format=TIME_FORMAT)


@pytest.fixture(scope="module")
def local_files(tmp_path_factory):
    """November and December 2020 of New York local time, each from real NY Harbor days."""
    folder = tmp_path_factory.mktemp("local-months")
    config = load_config(CONFIGS / "smoke.toml")
    ingest_flow([str(bundled_sample_path())], config, folder / "scratch")
    week = archive_as_noaa(folder / "scratch")
    first = week["BaseDateTime"].min().replace(hour=0, minute=0, second=0)
    days = week.filter(pl.col("BaseDateTime") < first + timedelta(days=DAYS))
    months = {"2020-11": (datetime(2020, 11, 1), datetime(2020, 11, 30))}
    months["2020-12"] = (datetime(2020, 12, 1), datetime(2020, 12, 31))
    files = []
    for month, (first_day, last_day) in months.items():
        files.append(folder / f"harbour_{month}.csv")
        local_month(days, files[-1], first_day, last_day)
    return files


def test_the_second_local_month_tests_and_the_spill_over_is_partial(local_files, tmp_path):
    path, data = tmp_path / "local.toml", tmp_path / "data"
    edited_config(CONFIGS / "smoke.toml", path, {"split": {"kind": "time"}})
    config = load_config(path).model_copy(update={"sources": {"harbour": SourceMapping(**LOCAL)}})
    november, december = local_files
    assert ingest_flow([str(november)], config, data)[0].months == ("2020-11", "2020-12")
    with pytest.raises(warehouse.StageError, match=r"has 1: 2020-11 \(and partial 2020-12"):
        prepare_flow(config, data)  # a month and its sliver: it waits for the next month
    assert "2020-12: 1 file(s)" in (
        status := status_text(data, config, tmp_path / "build", expand_grid)
    )
    assert "2020-12" in next(line for line in status.splitlines() if "partial" in line)

    ingest_flow([str(december)], config, data)
    assert prepare_flow(config, data)["status"] == "prepared"
    status = status_text(data, config, tmp_path / "build", expand_grid)
    partial = [line.split(":")[0].strip() for line in status.splitlines() if "partial" in line]
    assert partial == ["2021-01"]  # December's own last hours, in UTC
    spans = dict(query(data, "select split, min(start_ts) from fct_segments group by split"))
    assert spans["test"] >= datetime(2020, 12, 1) > max(spans["train"], spans["validation"])
    by_split = query(data, "select split, list(distinct mmsi) from fct_segments group by split")
    vessels = {split: set(mmsis) for split, mmsis in by_split}
    assert vessels["test"] == vessels["train"] | vessels["validation"]  # all of its vessels
    with warehouse.connect(data, read_only=True) as con:
        sentence = period_tested(con, current_facts(data, current_version(con)))
    assert f"Tested on {len(vessels['test'])} vessels" in sentence
    assert "test months 2020-12, trained on 2020-11" in sentence
    assert "not tested on the partial month 2021-01" in sentence
