"""Where a command may write its outputs: outside the data dir, never over what it did not write."""

from collections.abc import Callable
from pathlib import Path

import pyarrow.parquet as pq

MARKER_KEY = b"vessel-pinn"  # Parquet key-value metadata naming the command that wrote the file


class OutputError(ValueError):
    """An output path that would replace something the command must not replace."""


def _inside(path: Path, folder: Path) -> bool:
    return path == folder or folder in path.parents


def _kind(path: Path) -> str:
    if path.is_symlink():
        return "a symbolic link"
    if path.is_dir():
        return "a folder"
    return "not a regular file (a device, fifo or socket)"


def check_output(out: Path, data_dir: Path, written_before: Callable[[Path], bool]) -> Path:
    """`out` made absolute; refused when it lies in the data dir, is not a regular file, or is
    a file this command did not write before (`written_before` says which files it did)."""
    out = Path(out).absolute()
    if _inside(out.resolve(), Path(data_dir).resolve()):
        raise OutputError(
            f"{out}: inside the data dir {Path(data_dir).resolve()}, which holds the archive and "
            "the warehouse; write outputs elsewhere"
        )
    if out.is_symlink() or out.exists():
        if out.is_symlink() or not out.is_file():
            raise OutputError(f"{out}: exists and is {_kind(out)}; it is not replaced")
        if not written_before(out):
            raise OutputError(
                f"{out}: exists and was not written by this command; it is not replaced "
                "(move it, or choose another path)"
            )
    return out


def parquet_written_by(command: str) -> Callable[[Path], bool]:
    """Whether a file is a Parquet file whose metadata says `command` wrote it."""

    def written(path: Path) -> bool:
        try:
            metadata = pq.read_schema(path).metadata or {}
        except Exception:  # not Parquet, unreadable: not ours
            return False
        return metadata.get(MARKER_KEY) == command.encode()

    return written


def marker(command: str) -> dict[bytes, bytes]:
    """The Parquet key-value metadata that marks a file as written by `command`."""
    return {MARKER_KEY: command.encode()}
