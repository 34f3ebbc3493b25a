"""Progress lines for people at a terminal; silent in tests, pipes and with --quiet."""

import os
import sys

_ENV = "VESSEL_PINN_PROGRESS"  # inherited by worker processes, so they report epochs too


def enable(on: bool) -> None:
    """Turn progress lines on or off for this process and the workers it starts."""
    os.environ[_ENV] = "1" if on else "0"


def enabled() -> bool:
    """Whether progress lines are on."""
    return os.environ.get(_ENV) == "1"


def report(message: str) -> None:
    """Print one progress line to stderr when enabled."""
    if enabled():
        print(message, file=sys.stderr, flush=True)


def bar(done: int, total: int, width: int = 24) -> str:
    """A text progress bar: `[######------]  3/10`."""
    filled = round(width * done / total) if total else width
    return f"[{'#' * filled}{'-' * (width - filled)}] {done:>{len(str(total))}}/{total}"
