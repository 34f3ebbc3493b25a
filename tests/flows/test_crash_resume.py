"""A crash in the middle of the grid: SIGKILL everything, rerun, nothing finished is trained again."""

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from tasks import warehouse
from tests.configs import edited_config
from tests.conftest import CONFIGS

pytestmark = pytest.mark.slow  # trains models

CLI = [sys.executable, "-m", "flows.cli"]


def config(tmp_path: Path) -> Path:
    path = tmp_path / "crash.toml"
    edited_config(CONFIGS / "smoke.toml", path, {"train": {"epochs": 4, "patience": 5}})
    return path


def run_cli(tmp_path: Path, cfg: Path, data: Path) -> subprocess.Popen:
    env = os.environ | {"PREFECT_HOME": str(tmp_path / f"prefect-{data.name}")}
    env.pop("PREFECT_API_URL", None)
    args = [
        *CLI,
        "run",
        "--quiet",
        "--config",
        str(cfg),
        "--data-dir",
        str(data),
        "--build-dir",
        str(tmp_path / "build"),
    ]
    return subprocess.Popen(
        args,
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
        start_new_session=True,
    )


def finished(data: Path) -> set[str]:
    return (
        {p.parent.name for p in (data / "runs").glob("*/result.json")}
        if (data / "runs").exists()
        else set()
    )


def metrics(data: Path) -> list[tuple]:
    con = warehouse.connect(data, read_only=True)
    try:
        # rounded to a micrometre: DuckDB's parallel avg sums in no fixed order (last-bit noise)
        return con.execute(
            'select run_id, "case", windows, round(ade_m, 6), round(fde_m, 6) from fct_metrics '
            "order by all"
        ).fetchall()
    finally:
        con.close()


def test_sigkill_during_training_then_rerun_resumes(tmp_path):
    cfg, data = config(tmp_path), tmp_path / "crashed"
    proc = run_cli(tmp_path, cfg, data)
    deadline = time.monotonic() + 300
    while len(finished(data)) < 2 and proc.poll() is None and time.monotonic() < deadline:
        time.sleep(0.2)
    assert proc.poll() is None, "the run ended before it could be killed:\n" + proc.stdout.read()
    os.killpg(proc.pid, signal.SIGKILL)  # the whole session: CLI, API server, workers
    proc.wait(timeout=30)
    time.sleep(1)
    survivors = finished(data)
    assert 2 <= len(survivors) < 20
    stamps = {r: (data / "runs" / r / "result.json").stat().st_mtime_ns for r in survivors}

    again = run_cli(tmp_path, cfg, data)
    out, _ = again.communicate(timeout=600)
    assert again.returncode == 0, out
    assert f"20 runs, {20 - len(survivors)} trained now" in out
    assert {r: (data / "runs" / r / "result.json").stat().st_mtime_ns for r in survivors} == stamps
    assert not list((data / "runs").glob(".*"))  # the killed runs' partial folders were swept

    clean = tmp_path / "uninterrupted"
    whole = run_cli(tmp_path, cfg, clean)
    out, _ = whole.communicate(timeout=600)
    assert whole.returncode == 0, out
    assert metrics(data) == metrics(clean)
