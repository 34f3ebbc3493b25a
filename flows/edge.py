"""What every entry point does once: set up output, read the config, make folders absolute."""

import errno
import os
import sys
from collections.abc import Callable
from pathlib import Path
from typing import NoReturn, TypeVar

import typer

from tasks.config import Config, load_config
from tasks.paths import DataDir

T = TypeVar("T")


def read_config(path: str | Path | None) -> Config:
    """The validated config at `path` (the default config when None); the one read per run."""
    return load_config(path)


def absolute(path: str | Path) -> Path:
    """`path` made absolute, so that nothing stored depends on the working directory."""
    return Path(path).resolve()


def warehouse_dir(path: Path, required: bool = True) -> Path:
    """`path` made absolute; refused, creating nothing, when it holds no warehouse yet (unless
    not `required`) or one that cannot be opened for writing: before Prefect starts."""
    from tasks import warehouse

    def check() -> Path:
        if required or (Path(path) / warehouse.WAREHOUSE_FILE).exists():
            warehouse.require(path)
            warehouse.connect(path).close()
        return absolute(path)

    return guarded(check)


class GuardedApp(typer.Typer):
    """The command line; an unexpected exception is one line, its traceback in a log file."""

    def __call__(self, *args: object, **kwargs: object) -> object:
        try:
            return super().__call__(*args, **kwargs)
        except Exception as exc:  # anything the commands did not expect
            log = crash_log()
            typer.secho(
                f"error: unexpected {type(exc).__name__}: {exc} (traceback: {log})",
                fg="red",
                err=True,
            )
            raise SystemExit(1) from None


def crash_log() -> Path:
    """Write the current traceback under `<data-dir>/logs/` (else the temp dir); its path."""
    import tempfile
    import traceback
    from datetime import UTC, datetime

    argv = sys.argv
    data_dir = (
        Path(argv[argv.index("--data-dir") + 1]) if "--data-dir" in argv[:-1] else Path("data")
    )
    name = f"crash-{datetime.now(UTC).strftime('%Y%m%dT%H%M%S%fZ')}.log"
    try:
        folders = [DataDir(data_dir).logs] if data_dir.is_dir() else []  # never creates it
    except OSError:  # a name too long, no permission
        folders = []
    for folder in [*folders, Path(tempfile.gettempdir())]:
        try:
            folder.mkdir(parents=True, exist_ok=True)
            (folder / name).write_text(" ".join(argv) + "\n\n" + traceback.format_exc())
            return folder / name
        except OSError:
            continue
    return Path(name)


def setup_output(verbose: bool, quiet: bool) -> None:
    """Prefect's log level and our progress lines, before Prefect is imported."""
    # Before Prefect is imported: its log level is read once, at import. Without --verbose an
    # expected failure is our one `error:` line, not Prefect's log of the failed task run.
    os.environ["PREFECT_LOGGING_LEVEL"] = "INFO" if verbose else "CRITICAL"
    if "prefect" in sys.modules:  # already imported (a caller in-process): set its loggers too
        import logging

        level = logging.INFO if verbose else logging.CRITICAL
        for name in [n for n in logging.root.manager.loggerDict if n.startswith("prefect")]:
            logging.getLogger(name).setLevel(level)
    from tasks import progress

    progress.enable(sys.stderr.isatty() and not quiet)


def fail(exc: Exception) -> NoReturn:
    """Print `exc` as one red `error:` line (non-printing characters as ?) and exit 1."""
    text = " / ".join(line.strip() for line in str(exc).splitlines() if line.strip())
    text = "".join(c if c.isprintable() else "?" for c in text)
    typer.secho(f"error: {text}", fg="red", err=True)
    raise typer.Exit(code=1)


def expected_errors() -> tuple[type[Exception], ...]:
    """The errors a command reports as one line; anything else is a crash with a log."""
    from tasks.config import ConfigError
    from tasks.ingest.inputs import IngestError
    from tasks.outputs import OutputError
    from tasks.prepare.quality.suites import GateFailed
    from tasks.sufficiency import NotEnoughData
    from tasks.train.plan import GridFailed
    from tasks.warehouse import StageError

    expected = (ConfigError, IngestError, GateFailed, StageError, GridFailed, OutputError)
    return (*expected, NotEnoughData)


# What the machine, not the input or the code, refuses: a read-only or full disk, a missing
# permission, a name too long. Each is one line naming the path, never a crash log.
ENVIRONMENT_ERRNOS = {
    errno.EROFS: "is on a read-only file system",
    errno.EACCES: "permission denied",
    errno.EPERM: "operation not permitted",
    errno.ENOSPC: "no space left on the device",
    errno.EDQUOT: "disk quota exceeded",
    errno.EFBIG: "file too large for the file system or its limit",
    errno.ENAMETOOLONG: "the path is too long",
}
ENVIRONMENT_TEXTS = {
    "Read-only file system": errno.EROFS,
    "Permission denied": errno.EACCES,
    "No space left on device": errno.ENOSPC,
    "Disk quota exceeded": errno.EDQUOT,
    "File too large": errno.EFBIG,
    "File name too long": errno.ENAMETOOLONG,
}


def environment_problem(exc: BaseException) -> str | None:
    """One line for an error the machine raised (read-only, full, no permission), else None."""
    code = getattr(exc, "errno", None)
    if code not in ENVIRONMENT_ERRNOS:
        code = next((c for text, c in ENVIRONMENT_TEXTS.items() if text in str(exc)), None)
    if code is None:
        return None
    where = getattr(exc, "filename", None) or _quoted_path(str(exc)) or "a path it writes"
    return f"{str(where)[:300]}: {ENVIRONMENT_ERRNOS[code]} ({str(exc)[:300]})"


def _quoted_path(text: str) -> str | None:
    start = text.find('"')
    end = text.find('"', start + 1)
    return text[start + 1 : end] if 0 <= start < end else None


DAMAGE_TEXTS = (  # what DuckDB and Arrow say of a file that is truncated, altered or gone
    "Could not read enough bytes",
    "No magic bytes found",
    "magic bytes not found",
    "No files found that match the pattern",
    "Corrupt",
    "checksum",
    "Couldn't deserialize thrift",
)


def damage_problem(exc: BaseException) -> str | None:
    """One line for a data dir file that is damaged or missing under a stage, else None."""
    text = " ".join(str(exc).split())
    if not any(marker in text for marker in DAMAGE_TEXTS):
        return None
    return (
        f"a file of the data dir is damaged, truncated or missing ({text[:400]}): run "
        "`vessel-pinn verify` to list what is wrong and what to do; nothing was changed"
    )


def guarded(call: Callable[[], T], passing: tuple[type[Exception], ...] = ()) -> T:
    """`call()`, with an expected error turned into one `error:` line and exit status 1; the
    `passing` errors are raised as they are, for the command to print what came before them."""
    try:
        return call()
    except passing:
        raise
    except expected_errors() as exc:
        fail(exc)
        raise  # unreachable: fail exits
    except Exception as exc:
        problem = environment_problem(exc) or damage_problem(exc)
        if type(exc).__name__ == "OutOfMemoryException":  # DuckDB's, within its memory_limit
            problem = f"DuckDB ran out of memory ({exc}); raise [warehouse] memory_limit"
        if problem is None:
            raise
        fail(RuntimeError(problem))
