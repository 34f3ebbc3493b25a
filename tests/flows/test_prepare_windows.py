"""The whole prepare flow on the bundled NY Harbor week: windows in every split, reruns do nothing."""

import shutil
from pathlib import Path

import polars as pl
import pytest

from flows.ingest import ingest_flow
from flows.prepare import prepare_flow
from tasks import warehouse
from tasks.config import QualityConfig, load_config
from tasks.dataset.window_dataset import WindowDataset
from tasks.prepare.quality import gates, suites
from tests.conftest import CONFIGS
from tests.flows.smoke import query

DEMO = str(CONFIGS / "demo.toml")


@pytest.fixture(scope="module")
def prepared(tmp_path_factory, ny_week_path):
    data = tmp_path_factory.mktemp("ny")
    ingest_flow([str(ny_week_path)], load_config(DEMO), data)
    return data, prepare_flow(load_config(DEMO), data)


@pytest.fixture(scope="module")
def ny_week_path():
    from tasks.samples import bundled_sample_path

    return bundled_sample_path()


def test_windows_in_all_three_splits(prepared):
    data, outcome = prepared
    assert outcome["status"] == "prepared"
    rows = query(data, "select split, horizon_steps, windows from fct_split_summary")
    assert {split for split, _, _ in rows} == {"train", "validation", "test"}
    assert all(windows > 0 for _, _, windows in rows)
    assert {h for _, h, _ in rows} == set(load_config(DEMO).windows.horizons)
    counts = query(
        data,
        "select rows_in, rows_out, sum(rows_removed) from quality_counts where stage = 'fct_segments' group by all",
    )
    ((rows_in, rows_out, removed),) = counts
    assert rows_in == rows_out + removed
    assert query(data, "select count(*) from fct_segments") == [(rows_out,)]
    gates_ok = query(data, "select gate, bool_and(success) from quality_results group by 1")
    assert dict(gates_ok) == dict.fromkeys(gates.GATES, True)


def test_second_run_does_no_work(prepared):
    data, outcome = prepared
    folder = Path(query(data, "select folder from data_versions where is_current")[0][0])
    stamp = (folder / "windows.parquet").stat().st_mtime_ns
    again = prepare_flow(load_config(DEMO), data)
    assert again == {"data_version": outcome["data_version"], "status": "up to date", "stages": []}
    assert (folder / "windows.parquet").stat().st_mtime_ns == stamp


def test_points_are_on_a_uniform_grid_and_queryable(prepared):
    data, _ = prepared
    steps = query(
        data,
        "select distinct epoch(ts - lag(ts) over (partition by segment_id order by ts)) from fct_trip_points",
    )
    assert {s for (s,) in steps if s is not None} == {120.0}
    leaked = query(
        data,
        "select count(*) from (select mmsi from fct_segments group by 1 having count(distinct split) > 1)",
    )
    assert leaked == [(0,)]


def test_dataset_reads_the_published_windows(prepared):
    data, _ = prepared
    folder = Path(query(data, "select folder from data_versions where is_current")[0][0])
    dataset = WindowDataset(folder, "test", horizon=10, input_steps=15)
    expected = query(
        data, "select count(*) from fct_windows where split = 'test' and horizon_steps = 10"
    )
    assert len(dataset) == expected[0][0] > 0
    x, y, state = dataset[len(dataset) - 1]
    assert tuple(x.shape) == (15, 6) and tuple(y.shape) == (10, 2)
    assert 40.0 < state[0].item() < 41.5 and -75.0 < state[1].item() < -73.0  # New York Harbor


def test_windows_gate_catches_a_vessel_in_two_splits(prepared, tmp_path):
    data, _ = prepared
    folder = Path(query(data, "select folder from data_versions where is_current")[0][0])
    staging = tmp_path / "staging"
    shutil.copytree(folder, staging)
    segments = pl.read_parquet(staging / "segments.parquet")
    many = (
        segments.filter(pl.col("split") == "train").group_by("mmsi").len().filter(pl.col("len") > 1)
    )
    victim = segments.filter(pl.col("mmsi") == many["mmsi"].min())["segment_id"].min()
    leaked = segments.with_columns(
        pl.when(pl.col("segment_id") == victim)
        .then(pl.lit("test"))
        .otherwise("split")
        .alias("split")
    )
    leaked.write_parquet(staging / "segments.parquet")
    params = gates.gate_params(load_config(DEMO)) | {"staging": str(staging)}
    con = warehouse.connect(data, read_only=True)
    try:
        result = suites.validate(con, gates.fct_windows(con, params), QualityConfig())
    finally:
        con.close()
    assert [c.expectation for c in result.failures()] == ["check_vessels_in_two_splits"]


def test_a_published_version_describes_itself_and_training_reads_that(prepared, tmp_path):
    from tasks.dataset.facts import load_prepared
    from tasks.train.plan import current_windows
    from tests.configs import edited_config

    data, outcome = prepared
    folder = Path(query(data, "select folder from data_versions where is_current")[0][0])
    facts = load_prepared(folder)
    assert facts.data_version == outcome["data_version"] == folder.name
    assert (facts.input_steps, facts.step_s, facts.horizons) == (15, 120.0, [10])
    assert facts.settings["clean"]["min_points"] == 300 and facts.settings["windows"][
        "horizons"
    ] == [10]
    assert len(facts.code_digest) == len(facts.config_digest) == 64
    assert all((folder / name).exists() for name in facts.files.values())
    # a later config with other windows changes nothing about the published data's shape
    other = edited_config(Path(DEMO), tmp_path / "other.toml", {"windows": {"input_steps": 20}})
    assert facts.shaped(other).windows.input_steps == 15
    assert facts.shaped(other).train == other.train  # only the shaping sections are the data's
    version, windows = current_windows(data, [])
    assert (version, windows.input_steps, windows.step_s) == (facts.data_version, 15, 120.0)


def test_a_version_prepared_before_prepared_json_still_gives_its_window_shape(prepared, tmp_path):
    from tasks.dataset.facts import load_prepared
    from tasks.dataset.files import PREPARED_FILE

    data, _ = prepared
    folder = Path(query(data, "select folder from data_versions where is_current")[0][0])
    old = tmp_path / folder.name
    shutil.copytree(folder, old)
    (old / PREPARED_FILE).unlink()
    facts = load_prepared(old)
    assert (facts.input_steps, facts.step_s, facts.horizons) == (15, 120.0, [10])
    config = load_config(DEMO)
    assert facts.settings is None and facts.shaped(config) is config


def test_worker_processes_build_the_trip_points_threads_build(prepared, tmp_path):
    data, outcome = prepared  # the bundled week is small: its buckets were built on threads
    other = tmp_path / "on-processes"
    shutil.copytree(data, other, ignore=shutil.ignore_patterns("prepared", "cache"))
    config = load_config(DEMO)
    processes = config.executor.model_copy(update={"pool_min_points": 0})
    again = prepare_flow(config.model_copy(update={"executor": processes}), other)
    version = outcome["data_version"]
    assert again["data_version"] == version and again["trips"]["cached"] == 0
    threads, pool = (d / "prepared" / version for d in (data, other))
    names = sorted(p.name for p in threads.iterdir() if p.suffix in (".parquet", ".npy"))
    assert names == sorted(p.name for p in pool.iterdir() if p.suffix in (".parquet", ".npy"))
    assert len(names) >= 9
    for name in names:
        assert (threads / name).read_bytes() == (pool / name).read_bytes(), name
