"""Progress lines for people at a terminal; silent in tests, pipes and with --quiet."""

import sys

_enabled = False


def enable(on: bool) -> None:
    """Turn progress lines on or off for this process."""
    global _enabled
    _enabled = on


def report(message: str) -> None:
    """Print one progress line to stderr when enabled."""
    if _enabled:
        print(message, file=sys.stderr, flush=True)
