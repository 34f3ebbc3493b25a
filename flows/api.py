"""One Prefect API for a flow and its worker processes, so no worker starts its own server."""

import ctypes
import importlib
import importlib.util
import logging
import os
import signal
import socket
import subprocess
import sys
import time
import urllib.error
import urllib.request
from collections.abc import Iterator
from contextlib import closing, contextmanager
from pathlib import Path
from typing import Any

PR_SET_PDEATHSIG = 1  # linux/prctl.h
SERVER_FACTORY = "prefect.server.api.server:create_app"
PORT_IN_USE = 3  # uvicorn's exit status when it cannot bind
EPHEMERAL_ENV = {
    "PREFECT_UI_ENABLED": "0",
    "PREFECT__SERVER_EPHEMERAL": "1",
    "PREFECT__SERVER_FINAL": "1",
}


def _die_with_parent(parent: int) -> None:
    """In the forked child: ask the kernel for SIGTERM when the forking parent dies."""
    try:
        ctypes.CDLL(None, use_errno=True).prctl(PR_SET_PDEATHSIG, signal.SIGTERM)
    except (OSError, AttributeError):  # not Linux: the server outlives a killed parent
        return
    if os.getppid() != parent:  # the parent died before prctl took effect
        os._exit(1)


def _free_port() -> int:
    with closing(socket.socket(socket.AF_INET, socket.SOCK_STREAM)) as sock:
        sock.bind(("127.0.0.1", 0))
        return sock.getsockname()[1]


class LocalServer:
    """Prefect 3's local server (its own uvicorn command and environment) as a child process
    that is launched before Prefect is imported here, dies with this process, holds no pipe."""

    def __init__(self) -> None:
        self.port = _free_port()
        self.process = self._launch()

    @property
    def api_url(self) -> str:
        """The API address workers and clients use."""
        return f"http://127.0.0.1:{self.port}/api"

    def _launch(self) -> subprocess.Popen[Any]:
        spec = importlib.util.find_spec("prefect")  # finds the package without importing it
        app_dir = Path(spec.origin).parent.parent if spec and spec.origin else Path.cwd()
        command = [sys.executable, "-m", "uvicorn", "--app-dir", str(app_dir)]
        command += ["--factory", SERVER_FACTORY, "--host", "127.0.0.1", "--port", str(self.port)]
        parent = os.getpid()
        return subprocess.Popen(
            [*command, "--log-level", "error", "--lifespan", "on"],
            env={**os.environ, **EPHEMERAL_ENV},
            stdin=subprocess.DEVNULL,
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
            preexec_fn=lambda: _die_with_parent(parent),
        )

    def wait_ready(self, timeout_s: float) -> None:
        """Block until the API answers its health check (a busy port gets another one)."""
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            if self.process.poll() == PORT_IN_USE:
                self.port = _free_port()
                self.process = self._launch()
            elif self.process.poll() is not None:
                break
            try:
                with urllib.request.urlopen(f"{self.api_url}/health", timeout=2) as answer:
                    if answer.status == 200:
                        return
            except (urllib.error.URLError, ConnectionError, TimeoutError):
                pass
            time.sleep(0.1)
        status = self.process.poll()
        exited = f" (it exited with status {status})" if status is not None else ""
        self.stop()
        raise RuntimeError(
            f"the local Prefect server did not start in {timeout_s:g} s{exited}; raise "
            "PREFECT_SERVER_EPHEMERAL_STARTUP_TIMEOUT_SECONDS, or set PREFECT_API_URL to a "
            "running server (`prefect server start`)"
        )

    def stop(self) -> None:
        """Terminate the server, killing it after 5 s."""
        self.process.terminate()
        try:
            self.process.wait(timeout=5)
        except subprocess.TimeoutExpired:
            self.process.kill()
            self.process.wait()


def _import_quietly(modules: tuple[str, ...]) -> None:
    for name in modules:
        try:
            importlib.import_module(name)
        except ImportError:  # the flow's own import says what is wrong
            return


def _api_known() -> bool:
    """Whether an API is configured, as far as can be told without importing Prefect."""
    if os.environ.get("PREFECT_API_URL"):
        return True
    if "prefect.settings" not in sys.modules:  # a profile may name one: checked once imported
        return False
    from prefect.settings import get_current_settings

    return bool(get_current_settings().api.url)


@contextmanager
def shared_api(preload: tuple[str, ...] = ()) -> Iterator[str | None]:
    """Use the configured API if there is one; else start one local server for everything,
    importing Prefect and the `preload` modules while it boots in its own process."""
    server = None if _api_known() else LocalServer()
    from prefect.context import refresh_global_settings_context
    from prefect.settings import get_current_settings

    configured = get_current_settings().api.url
    if server is not None and configured:  # a Prefect profile names an API
        server.stop()
        server = None
    _import_quietly(preload)
    if server is None:
        yield configured
        return
    server.wait_ready(float(os.environ.get("PREFECT_SERVER_EPHEMERAL_STARTUP_TIMEOUT_SECONDS", 60)))
    os.environ["PREFECT_API_URL"] = server.api_url  # inherited by spawned workers
    refresh_global_settings_context()  # and seen by Prefect's own threads
    try:
        yield server.api_url
    finally:
        _drain_clients()
        os.environ.pop("PREFECT_API_URL", None)
        refresh_global_settings_context()
        server.stop()


def _drain_clients(timeout_s: float = 10.0) -> None:
    """Send the events and logs still queued, before the server stops (else Prefect logs it)."""
    from prefect.events.worker import EventsWorker
    from prefect.logging.handlers import APILogWorker

    for worker in (EventsWorker, APILogWorker):
        progress = logging.getLogger(worker.__name__)  # its "still processing items" warnings
        level = progress.level
        progress.setLevel(logging.ERROR)
        try:
            worker.drain_all(timeout=timeout_s)
        finally:
            progress.setLevel(level)
