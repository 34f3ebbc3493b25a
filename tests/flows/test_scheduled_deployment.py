"""For real: a Prefect server, the monthly deployment served beside it, one run triggered."""

import os
import signal
import socket
import subprocess
import sys
import time
import urllib.request
from pathlib import Path

import pytest
from prefect.settings import PREFECT_API_URL, temporary_settings

from tests.conftest import CONFIGS

pytestmark = pytest.mark.slow  # runs the monthly pipeline on a served deployment

PREFECT = Path(sys.executable).with_name("prefect")


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def start(args: list[str], env: dict, log: Path) -> subprocess.Popen:
    return subprocess.Popen(
        args, env=env, stdout=log.open("w"), stderr=subprocess.STDOUT, start_new_session=True
    )


def stop(proc: subprocess.Popen) -> None:
    if proc.poll() is None:
        os.killpg(proc.pid, signal.SIGTERM)
        try:
            proc.wait(timeout=30)
        except subprocess.TimeoutExpired:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait(timeout=10)


def wait_until(check, seconds: float, what: str) -> None:
    deadline = time.monotonic() + seconds
    while time.monotonic() < deadline:
        try:
            if check():
                return
        except Exception:  # not up yet
            pass
        time.sleep(1)
    pytest.fail(f"timed out waiting for {what}")


def _serve(tmp_path: Path, env: dict, build: Path) -> subprocess.Popen:
    """`vessel-pinn serve` of the smoke config, as a user starts it."""
    command = [sys.executable, "-m", "flows.cli", "serve", "--config", str(CONFIGS / "smoke.toml")]
    command += ["--data-dir", str(tmp_path / "data"), "--build-dir", str(build)]
    return start(command, env, tmp_path / "serve.log")


def _run_when_registered(url: str) -> object:
    """Wait for the served deployment and its cron, then run it once; the finished flow run."""
    from prefect.client.orchestration import get_client
    from prefect.deployments import run_deployment

    with temporary_settings(updates={PREFECT_API_URL: url}):

        def registered() -> bool:
            with get_client(sync_client=True) as client:
                deployment = client.read_deployment_by_name("vessel-pinn/monthly")
                return (
                    bool(deployment.schedules)
                    and deployment.schedules[0].schedule.cron == "0 3 2 * *"
                )

        wait_until(registered, 120, "the served deployment")
        return run_deployment("vessel-pinn/monthly", timeout=900)


def test_served_deployment_runs_the_pipeline_and_writes_the_report(tmp_path):
    port = free_port()
    url = f"http://127.0.0.1:{port}/api"
    env = os.environ | {"PREFECT_HOME": str(tmp_path / "prefect"), "PREFECT_API_URL": url}
    server_env = {k: v for k, v in env.items() if k != "PREFECT_API_URL"}
    server = start(
        [str(PREFECT), "server", "start", "--host", "127.0.0.1", "--port", str(port)],
        server_env,
        tmp_path / "server.log",
    )
    served = None
    try:
        wait_until(
            lambda: urllib.request.urlopen(f"{url}/health", timeout=2).status == 200,
            120,
            "the Prefect server",
        )
        build = tmp_path / "build"
        served = _serve(tmp_path, env, build)
        flow_run = _run_when_registered(url)
        assert flow_run.state.is_completed(), (tmp_path / "serve.log").read_text()[-3000:]
        report = build / "latest" / "index.html"
        assert report.exists() and 'id="table-headline"' in report.read_text()
    finally:
        if served is not None:
            stop(served)
        stop(server)
