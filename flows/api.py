"""One Prefect API for a flow and its worker processes, so no worker starts its own server."""

import ctypes
import importlib
import logging
import os
import signal
import subprocess
import sys
import threading
from collections.abc import Iterator
from contextlib import contextmanager
from typing import Any

import prefect
from prefect.server.api.server import SubprocessASGIServer
from prefect.settings import PREFECT_API_URL, get_current_settings, temporary_settings

PR_SET_PDEATHSIG = 1  # linux/prctl.h
SERVER_FACTORY = "prefect.server.api.server:create_app"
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


class OwnedServer(SubprocessASGIServer):
    """Prefect's local server as a child that dies with this process and holds no caller pipe."""

    def _run_uvicorn_command(self) -> subprocess.Popen[Any]:
        # Prefect 3's own command and environment, plus the parent-death signal and no pipes.
        app = ("--app-dir", str(prefect.__module_path__.parent), "--factory", SERVER_FACTORY)
        address = ("--host", "127.0.0.1", "--port", str(self.port))
        parent = os.getpid()
        return subprocess.Popen(
            [sys.executable, "-m", "uvicorn", *app, *address, "--log-level", "error"]
            + ["--lifespan", "on"],
            env={
                **os.environ,
                **EPHEMERAL_ENV,
                **get_current_settings().to_environment_variables(exclude_unset=True),
            },
            stdin=subprocess.DEVNULL,
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
            preexec_fn=lambda: _die_with_parent(parent),
        )


def _import_quietly(modules: tuple[str, ...]) -> None:
    for name in modules:
        try:
            importlib.import_module(name)
        except ImportError:  # the flow's own import says what is wrong
            return


@contextmanager
def shared_api(preload: tuple[str, ...] = ()) -> Iterator[str | None]:
    """Use the configured API if there is one; else start one local server for everything,
    importing the `preload` modules meanwhile (the server starts in its own process)."""
    if get_current_settings().api.url:
        yield get_current_settings().api.url
        return
    server = OwnedServer()
    importing = threading.Thread(target=_import_quietly, args=(preload,), daemon=True)
    importing.start()
    server.start(timeout=60)
    importing.join()
    os.environ["PREFECT_API_URL"] = server.api_url  # inherited by spawned workers
    try:
        with temporary_settings(updates={PREFECT_API_URL: server.api_url}):
            yield server.api_url
    finally:
        _drain_clients()
        os.environ.pop("PREFECT_API_URL", None)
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
