"""One Prefect API for a flow and its worker processes, so no worker starts its own server."""

import os
from collections.abc import Iterator
from contextlib import contextmanager

from prefect.settings import PREFECT_API_URL, get_current_settings, temporary_settings


@contextmanager
def shared_api() -> Iterator[str | None]:
    """Use the configured API if there is one; else start one local server for everything."""
    if get_current_settings().api.url:
        yield get_current_settings().api.url
        return
    from prefect.server.api.server import SubprocessASGIServer

    server = SubprocessASGIServer()
    server.start(timeout=60)
    os.environ["PREFECT_API_URL"] = server.api_url  # inherited by spawned workers
    try:
        with temporary_settings(updates={PREFECT_API_URL: server.api_url}):
            yield server.api_url
    finally:
        os.environ.pop("PREFECT_API_URL", None)
        server.stop()
