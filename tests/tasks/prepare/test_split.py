"""Vessel-level split: no leakage, proportions, determinism, stratification."""

import polars as pl
import pytest

from tasks.config import SplitConfig
from tasks.prepare.split.by_vessel import split_vessels


def vessels(n=200):
    types = [70, 80, 30, None]
    return pl.DataFrame(
        {"mmsi": range(366000000, 366000000 + n), "ship_type": [types[i % 4] for i in range(n)]}
    )


def test_every_vessel_in_exactly_one_split_with_the_papers_proportions():
    frame = vessels(203)
    split = split_vessels(frame, SplitConfig(seed=1))
    assert split["mmsi"].n_unique() == 203 == split.height
    counts = dict(split.group_by("split").len().iter_rows())
    for name, share in {"test": 0.10, "train": 0.72, "validation": 0.18}.items():
        assert abs(counts[name] - share * 203) <= 1, (name, counts)


def test_same_seed_same_split_other_seed_other_split():
    a = split_vessels(vessels(), SplitConfig(seed=1))
    assert a.equals(split_vessels(vessels(), SplitConfig(seed=1)))
    assert not a.equals(split_vessels(vessels(), SplitConfig(seed=2)))


def test_each_ship_type_reaches_every_split():
    split = split_vessels(vessels(400), SplitConfig(seed=3)).join(vessels(400), on="mmsi")
    per_type = split.group_by("ship_type", "split").len()
    assert per_type.height == 4 * 3
    tests = per_type.filter(pl.col("split") == "test")["len"].to_list()
    assert max(tests) - min(tests) <= 2


@pytest.mark.parametrize("n", [3, 5])
def test_tiny_fleets_still_fill_every_split(n):
    assert split_vessels(vessels(n), SplitConfig()).get_column("split").n_unique() == 3
