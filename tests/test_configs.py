"""The test-config helper: every shipped config round-trips, and a change that does not take fails."""

import tomllib

import pytest

from tests.configs import edited_config, to_toml
from tests.conftest import CONFIGS


@pytest.mark.parametrize("name", sorted(p.name for p in CONFIGS.glob("*.toml")))
def test_every_shipped_config_round_trips(name):
    settings = tomllib.loads((CONFIGS / name).read_text())
    assert tomllib.loads(to_toml(settings)) == settings


def test_declared_sources_and_inline_tables_round_trip():
    settings = {
        "clean": {"region": {"lon_min": -75.0, "lon_max": -73.5}, "lambdas": [0.1, float("inf")]},
        "sources": {"harbour": {"delimiter": ";", "columns": {"mmsi": "id", "ts": "when"}}},
    }
    assert tomllib.loads(to_toml(settings)) == settings


def test_a_change_is_read_back(tmp_path):
    config = edited_config(CONFIGS / "smoke.toml", tmp_path / "x.toml", {"train": {"epochs": 3}})
    assert config.train.epochs == 3 and config.grid.architectures == ["lstm", "cnn"]


def test_a_change_that_does_not_take_fails(tmp_path):
    with pytest.raises(Exception, match="epoch"):
        edited_config(CONFIGS / "smoke.toml", tmp_path / "x.toml", {"train": {"epoch": 3}})
