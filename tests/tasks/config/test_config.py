"""The config tree: shipped files load, unknown keys and bad values fail with dotted names."""

import pytest

from tasks.config import ConfigError, load_config
from tests.conftest import CONFIGS


@pytest.mark.parametrize(
    "name", ["default", "monthly", "paper", "demo", "smoke", "gulf", "salish", "georgia", "arctic"]
)
def test_shipped_configs_load(name):
    config = load_config(CONFIGS / f"{name}.toml")
    assert config.clean.min_points == 300 and config.clean.trip_gap_min == 60


def test_presets_carry_the_papers_regions():
    georgia = load_config(CONFIGS / "georgia.toml").clean.region
    arctic = load_config(CONFIGS / "arctic.toml").clean.region
    assert (georgia.lon_min, georgia.lon_max, georgia.lat_min, georgia.lat_max) == (
        -128,
        -122,
        48,
        51,
    )
    assert (arctic.lon_min, arctic.lon_max, arctic.lat_min, arctic.lat_max) == (-95, -75, 55, 66)


def test_paper_is_the_papers_formulation_and_default_the_products():
    paper = load_config(CONFIGS / "paper.toml")
    assert paper.clean.ship_types == ["cargo", "tanker"]
    assert paper.grid.targets == ["absolute"] and paper.train.loss == "mse"
    assert paper.train.grad_clip_norm == 0 and (paper.train.epochs, paper.train.batch_size) == (
        50,
        32,
    )
    assert len(paper.grid.architectures) == 6 and paper.grid.sizes == ["basic", "complex"]
    assert paper.grid.lambdas == [1e-4, 1e-3, 1e-2, 1e-1, 1.0] and paper.grid.horizons == [
        5,
        10,
        15,
    ]
    default = load_config(CONFIGS / "default.toml")
    assert default.clean.ship_types == ["cargo", "tanker"]
    assert "absolute" not in default.grid.targets and len(default.grid.seeds) >= 3


def test_real_kinematics_configs_cover_their_cuts():
    gulf, salish = (load_config(CONFIGS / f"{n}.toml") for n in ("gulf", "salish"))
    assert (gulf.clean.region.lat_min, gulf.clean.region.lon_max) == (27.0, -88.0)
    assert (salish.clean.region.lat_max, salish.clean.region.lon_min) == (49.5, -126.0)
    assert gulf.clean.ship_types == salish.clean.ship_types == "all"
    assert not gulf.ingest.bundled_sample and not salish.ingest.bundled_sample


def test_demo_takes_everything():
    demo = load_config(CONFIGS / "demo.toml")
    assert (
        demo.clean.ship_types == "all" and demo.clean.region is None and demo.ingest.bundled_sample
    )


@pytest.mark.parametrize(
    ("text", "dotted"),
    [
        ("[clean]\nmin_sog = 1.0\n", "clean.min_sog"),
        ("[clean]\nmin_points = -3\n", "clean.min_points"),
        ('[clean]\nship_types = ["cargo", "submarine"]\n', "clean.ship_types"),
        ("[clean.region]\nlon_min = 10\nlon_max = 5\nlat_min = 0\nlat_max = 1\n", "clean.region"),
        ("[sources.x]\ncolumns = { mmsi = 'id' }\n", "sources.x.columns"),
        ("[trian]\nepochs = 3\n", "trian"),
    ],
)
def test_bad_keys_and_values_name_the_setting(tmp_path, text, dotted):
    path = tmp_path / "bad.toml"
    path.write_text(text)
    with pytest.raises(ConfigError) as caught:
        load_config(path)
    assert str(path) in str(caught.value)
    assert f"  {dotted}:" in str(caught.value)


def test_config_is_frozen():
    config = load_config(CONFIGS / "default.toml")
    with pytest.raises(ValueError):
        config.clean.min_points = 5


def test_a_horizon_longer_than_a_segment_fails_at_load(tmp_path):
    path = tmp_path / "long.toml"
    path.write_text(
        "[segments]\nmin_duration_h = 0.5\n[windows]\nhorizons = [5, 20]\n[grid]\nhorizons = [5]\n"
    )
    with pytest.raises(ConfigError, match=r"windows\.horizons: input_steps \+ horizon = 35 steps"):
        load_config(path)


def test_unknown_architecture_and_non_positive_lambda_fail_at_load(tmp_path):
    for text, key in (
        ('[grid]\narchitectures = ["lstm", "rnn"]\n', "grid.architectures"),
        ("[grid]\nlambdas = [0.0]\n", "grid.lambdas"),
    ):
        path = tmp_path / "bad.toml"
        path.write_text(text)
        with pytest.raises(ConfigError, match=key):
            load_config(path)


@pytest.mark.parametrize(
    ("content", "message"),
    [
        (b"\x00\x01\xff\xfe", "not UTF-8 text"),
        (b"# a comment with \xd8 in latin-1\n[train]\nepochs = 2\n", "not UTF-8 text"),
        (None, "not a regular file"),  # a directory
    ],
)
def test_unreadable_configs_are_one_config_error_naming_the_file(tmp_path, content, message):
    path = tmp_path / "bad.toml"
    if content is None:
        path.mkdir()
    else:
        path.write_bytes(content)
    with pytest.raises(ConfigError, match=message) as caught:
        load_config(path)
    assert str(path) in str(caught.value)
