"""SIGINT during an ingest: stop at the next chunk, store nothing of the file being read."""

import signal
import threading
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from types import FrameType

from tasks.ingest.inputs import IngestError

_REQUESTED = threading.Event()


class IngestInterrupted(IngestError):
    """SIGINT stopped an ingest; `results` are the files stored before it."""

    def __init__(self, message: str, results: list | None = None) -> None:
        super().__init__(message)
        self.results = results or []


@contextmanager
def stopping_at_chunks() -> Iterator[None]:
    """While the body runs (in the main thread), SIGINT asks the ingest to stop at its next
    chunk; a second SIGINT stops it at once, as Python does."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return

    def request(signum: int, frame: FrameType | None) -> None:
        if _REQUESTED.is_set():
            raise KeyboardInterrupt
        _REQUESTED.set()

    previous = signal.signal(signal.SIGINT, request)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous)
        _REQUESTED.clear()


def check_interrupt(path: Path) -> None:
    """Raise IngestInterrupted, naming `path`, if SIGINT asked the ingest to stop."""
    if _REQUESTED.is_set():
        raise IngestInterrupted(
            f"{path}: interrupted (SIGINT) while ingesting it; nothing of it was stored"
        )
