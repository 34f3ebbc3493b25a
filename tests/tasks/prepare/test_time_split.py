"""The time split: months to splits, segments cut where a later split begins, no overlap."""

from datetime import datetime, timedelta

import polars as pl
import pytest

from tasks import warehouse
from tasks.config import SplitConfig
from tasks.dataset.months import partial_months
from tasks.prepare.split.by_time import month_periods, split_by_time

MONTHS = ["2024-01", "2024-02", "2024-03"]
HOUR = timedelta(hours=1)


def test_the_newest_months_test_and_validate_the_rest_train():
    assert month_periods(MONTHS, SplitConfig(kind="time")) == {
        "train": ["2024-01", "2024-02"],
        "validation": [],
        "test": ["2024-03"],
        "left_out": [],
    }
    own = SplitConfig(kind="time", validation_months=1, train_months=5)
    assert month_periods([*MONTHS, "2024-01"], own) == {
        "train": ["2024-01"],
        "validation": ["2024-02"],
        "test": ["2024-03"],
        "left_out": [],
    }
    rolling = SplitConfig(kind="time", train_months=1)
    assert month_periods(MONTHS, rolling)["train"] == ["2024-02"]


def test_a_partial_month_is_never_the_test_month_alone():
    positions = {"2024-01": 90_000, "2024-02": 100_000, "2024-03": 700}
    partial = partial_months(positions, 0.10)
    assert list(partial) == ["2024-03"] and partial["2024-03"] == pytest.approx(700 / 90_000)
    assert partial_months(positions, 0.005) == {}
    two = partial_months({"2024-01": 100_000, "2024-02": 6_000}, 0.10)  # a month and its sliver
    assert two == {"2024-02": pytest.approx(0.06)}
    periods = month_periods(MONTHS, SplitConfig(kind="time"), partial)
    assert periods == {
        "train": ["2024-01"],
        "validation": [],
        "test": ["2024-02"],
        "left_out": ["2024-03"],
    }
    with pytest.raises(warehouse.StageError, match=r"has 1: 2024-01 \(and partial 2024-02"):
        month_periods(MONTHS[:2], SplitConfig(kind="time"), ["2024-02"])


def test_too_few_months_names_the_settings():
    with pytest.raises(
        warehouse.StageError, match=r"validation_months \+ test_months = 2.*2024-01"
    ):
        month_periods(MONTHS[:2], SplitConfig(kind="time", validation_months=1))


def segment_points(segment_id, mmsi, start, hours):
    times = [start + k * timedelta(minutes=2) for k in range(int(hours * 30) + 1)]
    return pl.DataFrame(
        {"segment_id": segment_id, "mmsi": mmsi, "ts": times, "lat": 29.0, "lon": -90.0},
        schema_overrides={"ts": pl.Datetime("us")},
    )


def fixture_frames():
    feb = datetime(2024, 2, 1)
    parts = [
        segment_points(1, 100, datetime(2024, 1, 10), 5),  # January: train
        segment_points(2, 101, feb - 2 * HOUR, 6),  # crosses into February: cut, still 2 h
        segment_points(3, 102, feb - 4 * HOUR, 6),  # crosses: cut to 4 h, kept
        segment_points(4, 100, datetime(2024, 2, 3), 4),  # February: test, a vessel of train
        *(segment_points(10 + k, 200 + k, datetime(2024, 1, 12), 4) for k in range(10)),
    ]
    points = pl.concat(parts)
    segments = points.group_by("segment_id").agg(
        pl.col("mmsi").first(),
        pl.lit(70).alias("ship_type"),
        pl.col("ts").min().alias("start_ts"),
        pl.col("ts").max().alias("end_ts"),
        pl.len().alias("points"),
    )
    return points, segments.sort("segment_id")


def test_segments_are_cut_where_the_test_month_begins_and_splits_do_not_overlap():
    points, segments = fixture_frames()
    config = SplitConfig(kind="time", seed=1)
    kept, labelled, dropped, months = split_by_time(points, segments, config, 3 * 3600.0)
    assert months["test"] == ["2024-02"] and months["train"] == ["2024-01"]
    assert dropped == {
        "before_train_months": 0,
        "in_partial_month_after_test": 0,
        "cut_short_at_split_boundary": 1,
    }
    assert 2 not in labelled["segment_id"].to_list()
    three = labelled.filter(pl.col("segment_id") == 3).row(0, named=True)
    assert three["split"] in ("train", "validation") and three["end_ts"] < datetime(2024, 2, 1)
    assert three["points"] == kept.filter(pl.col("segment_id") == 3).height == 120
    test = labelled.filter(pl.col("split") == "test")
    assert test["segment_id"].to_list() == [4]
    earlier = labelled.filter(pl.col("split") != "test")
    assert earlier["end_ts"].max() < test["start_ts"].min()
    assert set(labelled["split"]) == {"train", "validation", "test"}
    per_vessel = earlier.group_by("mmsi").agg(pl.col("split").n_unique())
    assert per_vessel["split"].max() == 1  # train and validation vessels stay apart
    assert set(kept["segment_id"]) == set(labelled["segment_id"])


def test_segments_of_a_partial_month_after_the_test_month_are_left_out_and_counted():
    points, segments = fixture_frames()
    march = segment_points(30, 300, datetime(2024, 3, 1, 1), 4)
    points = pl.concat([points, march])
    extra = segments.head(1).with_columns(
        pl.lit(30).alias("segment_id"),
        pl.lit(300).alias("mmsi"),
        pl.lit(march["ts"].min()).alias("start_ts"),
        pl.lit(march["ts"].max()).alias("end_ts"),
        pl.lit(march.height).cast(pl.UInt32).alias("points"),
    )
    segments = pl.concat([segments, extra])
    config = SplitConfig(kind="time", seed=1)
    kept, labelled, dropped, months = split_by_time(
        points, segments, config, 3 * 3600.0, ["2024-03"]
    )
    assert months["test"] == ["2024-02"] and months["left_out"] == ["2024-03"]
    assert dropped["in_partial_month_after_test"] == 1
    assert 30 not in labelled["segment_id"].to_list() and 30 not in kept["segment_id"].to_list()


def test_the_same_seed_gives_the_same_time_split():
    points, segments = fixture_frames()
    config = SplitConfig(kind="time", seed=4)
    first = split_by_time(points, segments, config, 3 * 3600.0)
    second = split_by_time(points, segments, config, 3 * 3600.0)
    assert first[1].equals(second[1]) and first[0].equals(second[0])
