"""CSV text in bounded chunks cut at line ends, its empty lines dropped and counted."""

import io
import zipfile
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import BinaryIO

import numpy as np
import polars as pl

CHUNK_BYTES = 1 << 23  # 8 MB of text per parse: ~50,000 AIS rows
MAX_LINE_BYTES = 1 << 26
SHORT_LINE_BYTES = 24  # MMSI, time, lat and lon alone take more


class ChunkError(ValueError):
    """Text that cannot be cut into CSV lines, or a container that breaks while it is read."""


@dataclass(frozen=True)
class RawBatch:
    """Raw rows of one chunk (canonical input names and `row`, the 0-based data line)."""

    frame: pl.DataFrame
    empty_lines: int = 0
    first_empty: int | None = None
    lossy_rows: int = 0  # rows with bytes that are not UTF-8, decoded with replacements


@contextmanager
def open_bytes(path: Path, member: str | None) -> Iterator[BinaryIO]:
    """The file's bytes, or its zip member's, as a stream (nothing is extracted to disk)."""
    if member is None:
        with path.open("rb") as fh:
            yield fh
        return
    with zipfile.ZipFile(path) as archive, archive.open(member) as fh:
        yield fh


def line_chunks(fh: BinaryIO, path: Path) -> Iterator[bytes]:
    """Blocks of about CHUNK_BYTES that end at a line end (the last one may not)."""
    rest = b""
    while block := fh.read(CHUNK_BYTES):
        block = rest + block
        cut = block.rfind(b"\n") + 1
        if cut == 0 and len(block) > MAX_LINE_BYTES:
            raise ChunkError(f"{path}: a line longer than {MAX_LINE_BYTES >> 20} MB")
        rest = block[cut:]
        if cut:
            yield block[:cut]
    if rest:
        yield rest


def _empty_lines(chunk: bytes) -> np.ndarray:
    """Per line of `chunk`: True where it is empty (nothing, or only a carriage return)."""
    text = np.frombuffer(chunk, dtype=np.uint8)
    ends = np.flatnonzero(text == 10)
    if not chunk.endswith(b"\n"):
        ends = np.append(ends, len(chunk))
    starts = np.concatenate(([0], ends[:-1] + 1))
    lengths = ends - starts
    first = text[np.minimum(starts, len(chunk) - 1)]
    return (lengths == 0) | ((lengths == 1) & (first == 13))


def _without_empty(chunk: bytes, lines: int) -> tuple[bytes, np.ndarray | None]:
    """The chunk without its empty lines, and the indices of the kept lines (None: all kept).

    Only a chunk of many short lines is searched: a real AIS row is longer than
    SHORT_LINE_BYTES, and the few empty lines of a real dump parse as unparseable rows.
    """
    if lines * SHORT_LINE_BYTES < len(chunk):
        return chunk, None
    empty = _empty_lines(chunk)
    pieces = chunk[:-1].split(b"\n") if chunk.endswith(b"\n") else chunk.split(b"\n")
    kept = np.flatnonzero(~empty)
    return b"".join(pieces[i] + b"\n" for i in kept), kept


def _lossy_rows(chunk: bytes) -> int:
    if chunk.isascii():
        return 0
    try:
        chunk.decode("utf-8")
    except UnicodeDecodeError:
        return sum(1 for line in chunk.split(b"\n") if not _decodes(line))
    return 0


def _decodes(line: bytes) -> bool:
    try:
        line.decode("utf-8")
    except UnicodeDecodeError:
        return False
    return True


def line_count(chunk: bytes) -> int:
    """Lines in a chunk, the last counted whether or not it ends with a line end."""
    return chunk.count(b"\n") + (not chunk.endswith(b"\n"))


def parse_chunk(
    header: bytes, chunk: bytes, lines: tuple[int, int], columns: dict[str, str], delimiter: str
) -> RawBatch:
    """One chunk as raw rows; `lines` is (data lines before it, lines in it)."""
    offset, lines = lines
    text, kept = _without_empty(chunk, lines)
    frame = pl.read_csv(
        io.BytesIO(header + text),
        separator=delimiter,
        infer_schema=False,
        encoding="utf8-lossy",
        columns=list(columns.values()),
    ).select([pl.col(v).alias(k) for k, v in columns.items()])
    if kept is None or len(kept) != frame.height:  # quoted line ends: rows are not lines
        frame = frame.with_row_index("row", offset=offset)
        empty, first = 0, None
    else:
        frame = frame.with_columns(pl.Series("row", kept + offset, dtype=pl.UInt32))
        missing = np.setdiff1d(np.arange(lines), kept, assume_unique=True)
        empty, first = len(missing), (int(missing[0]) + offset if len(missing) else None)
    frame = frame.select(pl.col("row").cast(pl.Int64), *columns)
    return RawBatch(frame, empty, first, _lossy_rows(text))


def csv_batches(
    path: Path, member: str | None, columns: dict[str, str], delimiter: str
) -> Iterator[RawBatch]:
    """Every data line of a CSV (plain or a zip member) as raw rows, a chunk at a time."""
    offset = 0
    try:
        with open_bytes(path, member) as fh:
            chunks = line_chunks(fh, path)
            header, _, first = next(chunks, b"").partition(b"\n")
            header += b"\n"
            for chunk in _nonempty(first, chunks):
                lines = line_count(chunk)
                yield parse_chunk(header, chunk, (offset, lines), columns, delimiter)
                offset += lines
    except (zipfile.BadZipFile, EOFError, OSError) as exc:
        what = "zip is truncated or corrupt" if member else "cannot be read"
        raise ChunkError(f"{path}: {what}: {exc}") from exc
    except pl.exceptions.PolarsError as exc:
        raise ChunkError(f"{path}: malformed CSV after line {offset + 1}: {exc}") from exc


def _nonempty(first: bytes, rest: Iterator[bytes]) -> Iterator[bytes]:
    if first:
        yield first
    yield from rest
