"""The smoke grid on a real Dask cluster (a scheduler and two 1-thread workers on 127.0.0.1)."""

import os
import shutil
import socket
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import polars as pl
import pytest
from prefect.settings import get_current_settings

from flows.ingest import ingest_flow
from flows.prepare import prepare_flow
from flows.train_grid import train_flow
from tasks import warehouse
from tasks.config import load_config
from tasks.samples import bundled_sample_path
from tests.configs import edited_config
from tests.conftest import CONFIGS

pytestmark = pytest.mark.slow  # trains models

DASK = Path(sys.executable).with_name("dask")


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _dask(tmp_path: Path, *args: str) -> subprocess.Popen:
    """A `dask` command line process, quiet, with this session's Prefect API."""
    env = os.environ | {"PREFECT_API_URL": get_current_settings().api.url or ""}
    return subprocess.Popen(
        [str(DASK), *args],
        env=env,
        cwd=tmp_path,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )


def _wait_for_workers(address: str, workers: int, timeout_s: float = 60.0) -> None:
    from distributed import Client

    deadline = time.monotonic() + timeout_s
    while True:
        try:
            with Client(address, timeout=5) as client:
                if len(client.scheduler_info()["workers"]) == workers:
                    return
        except OSError:
            pass
        assert time.monotonic() < deadline, "the Dask cluster did not come up"
        time.sleep(0.5)


@pytest.fixture
def cluster(tmp_path):
    port = free_port()
    address = f"tcp://127.0.0.1:{port}"
    scheduler = _dask(
        tmp_path, "scheduler", "--host", "127.0.0.1", "--port", str(port), "--no-dashboard"
    )
    workers = [
        _dask(
            tmp_path,
            "worker",
            address,
            "--nthreads",
            "1",
            "--no-dashboard",
            "--local-directory",
            str(tmp_path / f"w{i}"),
        )
        for i in range(2)
    ]
    try:
        _wait_for_workers(address, 2)
        yield address
    finally:
        for proc in [*workers, scheduler]:
            proc.terminate()
        for proc in [*workers, scheduler]:
            try:
                proc.wait(timeout=20)
            except subprocess.TimeoutExpired:
                proc.kill()


def prepared_contents(data: Path) -> dict:
    """Every table and array of the current data version, read back."""
    (folder,) = (data / "prepared").glob("[0-9a-f]*")
    tables = {p.name: pl.read_parquet(p) for p in folder.glob("*.parquet")}
    return tables | {p.name: np.load(p) for p in folder.glob("*.npy")}


def smoke_metrics(tmp_path: Path, name: str, executor: dict) -> tuple[list[tuple], dict]:
    """The smoke grid prepared and trained on `executor`: its metrics, each run's test
    predictions, and the prepared data (under the key `prepared`)."""
    config = tmp_path / f"{name}.toml"
    edited_config(CONFIGS / "smoke.toml", config, {"executor": executor})
    data = tmp_path / name
    ingest_flow([str(bundled_sample_path())], load_config(config), data)
    prepare_flow(load_config(config), data)
    outcome = train_flow(load_config(config), data)
    assert outcome["trained"] == 20
    with warehouse.connect(data, read_only=True) as con:
        # rounded to a micrometre: DuckDB's parallel avg sums in no fixed order (last-bit noise)
        metrics = con.execute(
            'select run_id, "case", windows, round(ade_m, 6), round(fde_m, 6) from fct_metrics '
            "order by all"
        ).fetchall()
    predictions = {
        path.parent.name: pl.read_parquet(path) for path in data.glob("runs/*/predictions.parquet")
    }
    return metrics, predictions | {"prepared": prepared_contents(data)}


def test_prepare_and_grid_on_a_dask_cluster_match_the_process_pool(cluster, tmp_path):
    assert shutil.which(str(DASK))
    on_dask, dask_predictions = smoke_metrics(
        tmp_path, "dask", {"kind": "dask", "address": cluster, "prepare_buckets": 3}
    )
    on_pool, pool_predictions = smoke_metrics(  # worker processes even for the smoke sample
        tmp_path, "pool", {"kind": "process", "workers": 2, "pool_min_points": 0}
    )
    dask_prepared, pool_prepared = (
        dask_predictions.pop("prepared"),
        pool_predictions.pop("prepared"),
    )
    assert sorted(dask_prepared) == sorted(pool_prepared) and len(pool_prepared) >= 9
    for name, table in pool_prepared.items():  # 3 buckets on Dask, 8 in the pool: the same data
        same = np.array_equal if name.endswith(".npy") else pl.DataFrame.equals
        assert same(table, dask_prepared[name]), name
    assert on_dask == on_pool and len(on_dask) == 2 * (20 + 4)
    assert sorted(dask_predictions) == sorted(pool_predictions) and len(pool_predictions) == 24
    for run_id, frame in pool_predictions.items():  # the trained models agree to the bit
        assert frame.equals(dask_predictions[run_id]), run_id
