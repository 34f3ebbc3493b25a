"""Hostile configs: every setting finite and in range, named by its key, before any work."""

import os

import pytest

from tasks.config import ConfigError, load_config

SOURCE = '[sources.fjord]\ncolumns = {mmsi = "a", ts = "b", lat = "c", lon = "d"}\n'
REFUSED = {
    "nan_lambda": ("[grid]\nlambdas = [nan]\n", "grid.lambdas.0: Input should be a finite"),
    "inf_learning_rate": ("[train]\nlearning_rate = inf\n", "train.learning_rate"),
    "inf_clip": ("[train]\ngrad_clip_norm = inf\n", "train.grad_clip_norm"),
    "inf_gap": ("[clean]\ntrip_gap_min = inf\n", "clean.trip_gap_min"),
    "inf_max_sog": ("[clean]\nmax_sog_kn = inf\n", "clean.max_sog_kn"),
    "nan_step": ("[interpolate]\nstep_s = nan\n", "interpolate.step_s"),
    "nan_fraction": ("[ingest]\nmax_unparseable_fraction = nan\n", "ingest.max_unparseable"),
    "min_above_max_sog": (
        "[clean]\nmin_sog_kn = 10\nmax_sog_kn = 5\n",
        r"min_sog_kn \(10\) must not be above max_sog_kn \(5\)",
    ),
    "no_architectures": ("[grid]\narchitectures = []\n", "grid.architectures: List should"),
    "no_seeds": ("[grid]\nseeds = []\n", "grid.seeds"),
    "no_lambdas": ("[grid]\nlambdas = []\n", "grid.lambdas"),
    "no_horizons": ("[grid]\nhorizons = []\n", "grid.horizons"),
    "a_seed_twice": ("[grid]\nseeds = [0, 0]\n", "grid.seeds: .*0 repeated"),
    "ship_type_999": ("[clean]\nship_types = [999]\n", r"codes are 0–99, not \[999\]"),
    "ship_type_negative": ("[clean]\nship_types = [-1]\n", r"not \[-1\]"),
    "unknown_zone": (SOURCE + 'timezone = "Mars/Olympus"\n', "sources.fjord.timezone"),
    "empty_zone": (SOURCE + 'timezone = ""\n', "unknown time zone ''"),
    "non_ascii_delimiter": (SOURCE + 'delimiter = "§"\n', "sources.fjord.delimiter"),
    "a_column_twice": (
        '[sources.fjord]\ncolumns = {mmsi = "a", ts = "a", lat = "c", lon = "d"}\n',
        "mmsi and ts both read 'a'",
    ),
    "time_range_mixed_and_reversed": (
        "[clean]\ntime_start = 2020-02-01T01:00:00+01:00\ntime_end = 2020-02-01T00:00:00\n",
        "time_start must be before time_end",
    ),
    "no_memory": ('[warehouse]\nmemory_limit = "0GB"\n', "warehouse.memory_limit.*below 100 MB"),
    "nested_arrays": ("a = " + "[" * 5000 + "]" * 5000 + "\n", "nested too deeply"),
    "nested_tables": ("a = " + "{b = " * 3000 + "1" + "}" * 3000 + "\n", "nested too deeply"),
    "partial_fraction": ("[split]\npartial_month_fraction = 1.5\n", "split.partial_month"),
    "no_sectors": ("[prior]\nsectors = 0\n", "prior.sectors"),
    "nan_cell": ("[prior]\ncell_m = nan\n", "prior.cell_m"),
    "unknown_context": ('[grid]\ncontexts = ["roads"]\n', "grid.contexts.0"),
    "a_context_twice": ('[grid]\ncontexts = ["lanes", "lanes"]\n', "grid.contexts: .*repeated"),
    "unknown_output": ('[train]\noutput = "quantiles"\n', "train.output"),
    "gaussian_absolute": (
        '[train]\noutput = "gaussian"\n[grid]\ntargets = ["absolute", "residual"]\n',
        'train.output = "gaussian" needs metric targets',
    ),
}


@pytest.mark.parametrize("name", REFUSED)
def test_a_bad_setting_is_refused_at_load_naming_its_key(tmp_path, name):
    text, message = REFUSED[name]
    path = tmp_path / f"{name}.toml"
    path.write_text(text)
    with pytest.raises(ConfigError, match=message) as caught:
        load_config(path)
    assert str(path) in str(caught.value)


def test_a_zone_aware_start_and_a_naive_end_are_both_utc(tmp_path):
    path = tmp_path / "mixed.toml"
    path.write_text(
        "[clean]\ntime_start = 2020-01-01T01:00:00+01:00\ntime_end = 2020-02-01T00:00:00\n"
    )
    assert load_config(path).clean.time_start.utcoffset().total_seconds() == 3600


def test_a_config_saved_with_a_byte_order_mark_is_read(tmp_path):
    path = tmp_path / "bom.toml"
    path.write_bytes(b"\xef\xbb\xbf[train]\nepochs = 2\n")
    config = load_config(path)
    assert config.train.epochs == 2 and not config.source_text.startswith("\ufeff")


@pytest.mark.parametrize("kind", ["fifo", "device", "oversized"])
def test_a_config_that_is_no_regular_file_or_too_large_is_refused_unread(tmp_path, kind):
    from pathlib import Path

    path = tmp_path / "config.toml"
    if kind == "fifo":
        os.mkfifo(path)  # reading one would block until a writer came
    elif kind == "device":
        path = Path("/dev/zero")  # reading it would never end
    else:
        path.write_text("# padding\n" * 200_000)
    message = "larger than 1 MB" if kind == "oversized" else "not a regular file"
    with pytest.raises(ConfigError, match=message):
        load_config(path)
