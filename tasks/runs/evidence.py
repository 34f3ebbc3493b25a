"""A failed run's evidence: its traceback and last progress lines in `<run folder>/error.log`."""

import traceback
from collections.abc import Iterator
from contextlib import contextmanager
from datetime import UTC, datetime
from pathlib import Path

from tasks import atomic, progress
from tasks.runs.folder import ERROR_LOG


@contextmanager
def keeping_evidence(run_dir: Path) -> Iterator[None]:
    """Run the body; on an error write `run_dir/error.log` and re-raise. A run that completes
    replaces its whole folder, so an earlier failure's evidence goes with it."""
    progress.forget()
    try:
        yield
    except Exception as exc:
        write_evidence(Path(run_dir), exc)
        raise


def write_evidence(run_dir: Path, exc: BaseException) -> Path:
    """Write `exc`'s traceback and this process's recent progress lines to `run_dir/error.log`."""
    lines = progress.recent() or ["(none)"]
    text = (
        f"run {run_dir.name} failed at {datetime.now(UTC):%Y-%m-%d %H:%M:%S} UTC: "
        f"{type(exc).__name__}: {exc}\n\n"
        + "".join(traceback.format_exception(exc))
        + "\nlast progress lines:\n"
        + "\n".join(f"  {line}" for line in lines)
        + "\n"
    )
    run_dir.mkdir(parents=True, exist_ok=True)
    return atomic.write_text(run_dir / ERROR_LOG, text)
