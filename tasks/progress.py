"""Progress lines for people at a terminal; silent in tests, pipes and with --quiet."""

import os
import sys
from collections import deque

_ENV = "VESSEL_PINN_PROGRESS"  # inherited by worker processes, so they report epochs too
_RECENT: deque[str] = deque(maxlen=20)  # this process's last lines, shown or not: for error.log


def enable(on: bool) -> None:
    """Turn progress lines on or off for this process and the workers it starts."""
    os.environ[_ENV] = "1" if on else "0"


def enabled() -> bool:
    """Whether progress lines are on."""
    return os.environ.get(_ENV) == "1"


def report(message: str) -> None:
    """Print one progress line to stderr when enabled; keep it among the recent lines."""
    _RECENT.append(message)
    if enabled():
        print(message, file=sys.stderr, flush=True)


def bar(done: int, total: int, width: int = 24) -> str:
    """A text progress bar: `[######------]  3/10`."""
    filled = round(width * done / total) if total else width
    return f"[{'#' * filled}{'-' * (width - filled)}] {done:>{len(str(total))}}/{total}"


def recent() -> list[str]:
    """This process's last progress lines since `forget`, oldest first."""
    return list(_RECENT)


def forget() -> None:
    """Start a new list of recent lines (a worker, at each run it starts)."""
    _RECENT.clear()


def one_line(text: str | None, width: int = 240) -> str:
    """`text` (an error, say) as one line of at most `width` characters."""
    line = " ".join((text or "").split())
    return line if len(line) <= width else line[: width - 1] + "…"
