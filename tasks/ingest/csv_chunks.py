"""CSV text in bounded chunks cut at line ends; each line a raw row, or dropped and counted."""

import csv
import io
import zipfile
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from functools import partial
from pathlib import Path
from typing import BinaryIO

import numpy as np
import polars as pl

CHUNK_BYTES = 1 << 23  # 8 MB of text per parse: ~50,000 AIS rows
MAX_LINE_BYTES = 1 << 26
NEWLINE, CARRIAGE_RETURN, QUOTE = 10, 13, 34
KEPT, EMPTY, QUOTED, RAGGED, UNBALANCED_QUOTE = 0, 1, 2, 3, 4  # what became of each line
REASONS = {EMPTY: "empty_line", RAGGED: "ragged", UNBALANCED_QUOTE: "unbalanced_quote"}
csv.field_size_limit(MAX_LINE_BYTES)


class ChunkError(ValueError):
    """Text that cannot be cut into CSV lines, or a container that breaks while it is read."""


@dataclass(frozen=True)
class CsvLayout:
    """A CSV's shape from its header: fields per line, and the field index of each input."""

    fields: int
    indices: dict[str, int]  # canonical input name → 0-based field
    delimiter: str = ","


@dataclass(frozen=True)
class RawBatch:
    """Raw rows of one chunk (canonical input names and `row`, the 0-based data line)."""

    frame: pl.DataFrame
    dropped: dict[str, int] = field(default_factory=dict)  # reason → lines not made rows
    first_dropped: dict[str, int] = field(default_factory=dict)  # reason → its first line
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


def _too_long(path: Path, line: int) -> ChunkError:
    return ChunkError(
        f"{path}: line {line + 1} is longer than {MAX_LINE_BYTES >> 20} MB, the longest line "
        "ingest reads (an AIS row is under 1 kB): not a dump of AIS rows"
    )


def line_chunks(fh: BinaryIO, path: Path) -> Iterator[bytes]:
    """Blocks of about CHUNK_BYTES that end at a line end (the last one may not); a line
    longer than MAX_LINE_BYTES refuses the file, naming it (1-based, header included)."""
    rest, lines = b"", 0
    while block := fh.read(CHUNK_BYTES):
        block = rest + block
        first_end, cut = block.find(b"\n"), block.rfind(b"\n") + 1
        if first_end > MAX_LINE_BYTES or (cut == 0 and len(block) > MAX_LINE_BYTES):
            raise _too_long(path, lines)
        rest = block[cut:]
        if cut:
            lines += block.count(b"\n", 0, cut)
            yield block[:cut]
    if len(rest) > MAX_LINE_BYTES:
        raise _too_long(path, lines)
    if rest:
        yield rest


def line_count(chunk: bytes) -> int:
    """Lines in a chunk, the last counted whether or not it ends with a line end."""
    return chunk.count(b"\n") + (not chunk.endswith(b"\n"))


@dataclass(frozen=True)
class _Lines:
    """Where each line of a chunk starts, where its text stops (before CR LF) and ends."""

    starts: np.ndarray
    stops: np.ndarray
    ends: np.ndarray

    def per_line(self, positions: np.ndarray) -> np.ndarray:
        """How many of the byte `positions` fall in each line."""
        owner = np.searchsorted(self.ends, positions, side="right")
        return np.bincount(owner, minlength=len(self.ends))


def _lines(text: np.ndarray) -> _Lines:
    ends = np.flatnonzero(text == NEWLINE) + 1
    if len(text) and text[-1] != NEWLINE:
        ends = np.append(ends, len(text))
    starts = np.concatenate(([0], ends[:-1])).astype(ends.dtype)
    stops = ends - (text[ends - 1] == NEWLINE)
    crlf = (stops > starts) & (text[np.maximum(stops - 1, 0)] == CARRIAGE_RETURN)
    return _Lines(starts, stops - crlf, ends)


def _plain_frame(
    text: np.ndarray, lines: _Lines, keep: np.ndarray, layout: CsvLayout
) -> pl.DataFrame:
    """The kept unquoted lines, each with exactly the header's fields, as string columns."""
    names = list(layout.indices)
    if not keep.any():
        return pl.DataFrame(schema=dict.fromkeys(names, pl.String))
    kept = text if keep.all() else text[np.repeat(keep, lines.ends - lines.starts)]
    by_index = {index: name for name, index in layout.indices.items()}
    frame = pl.read_csv(
        io.BytesIO(kept.tobytes()),
        has_header=False,
        separator=layout.delimiter,
        quote_char=None,  # no quote on these lines: a field is its bytes between delimiters
        infer_schema=False,
        encoding="utf8-lossy",
        columns=sorted(by_index),
    )
    frame.columns = [by_index[i] for i in sorted(by_index)]  # read in field order
    return frame.select(names)


def _quoted_rows(
    chunk: bytes, lines: _Lines, rows: np.ndarray, layout: CsvLayout
) -> tuple[pl.DataFrame, np.ndarray, np.ndarray]:
    """Lines holding a quote, read by Python's csv: a quote opens a field only as its first
    character. Their frame, the kept lines' numbers, and a code per line (KEPT, RAGGED or
    UNBALANCED_QUOTE)."""
    names, kept, codes = list(layout.indices), [], np.zeros(len(rows), dtype=np.int8)
    for n, i in enumerate(rows):
        line = chunk[lines.starts[i] : lines.stops[i]].decode("utf-8", errors="replace")
        try:
            fields = next(csv.reader([line], delimiter=layout.delimiter, strict=True))
        except csv.Error:
            codes[n] = UNBALANCED_QUOTE
            continue
        if len(fields) != layout.fields:
            codes[n] = RAGGED
            continue
        kept.append([fields[layout.indices[name]] for name in names])
    columns = list(zip(*kept, strict=True)) if kept else [()] * len(names)
    frame = pl.DataFrame(
        dict(zip(names, columns, strict=True)), schema=dict.fromkeys(names, pl.String)
    )
    return frame, rows[codes == KEPT], codes


def _lossy_rows(chunk: bytes, lines: _Lines, kept: np.ndarray) -> int:
    """Kept lines with bytes that are not UTF-8."""
    if chunk.isascii():
        return 0
    try:
        chunk.decode("utf-8")
    except UnicodeDecodeError:
        return sum(
            not _decodes(chunk[lines.starts[i] : lines.stops[i]]) for i in np.flatnonzero(kept)
        )
    return 0


def _decodes(line: bytes) -> bool:
    try:
        line.decode("utf-8")
    except UnicodeDecodeError:
        return False
    return True


def parse_chunk(chunk: bytes, offset: int, layout: CsvLayout) -> RawBatch:
    """One chunk as raw rows; `offset` is the number of data lines before it. Every line is a
    row, or dropped and counted: empty, ragged (not the header's field count), or an
    unbalanced quote."""
    text = np.frombuffer(chunk, dtype=np.uint8)
    lines = _lines(text)
    fields = np.add.reduceat(text == ord(layout.delimiter), lines.starts, dtype=np.int32) + 1
    code = np.full(len(lines.ends), KEPT, dtype=np.int8)
    code[lines.per_line(np.flatnonzero(text == QUOTE)) > 0] = QUOTED
    code[(code == KEPT) & (fields != layout.fields)] = RAGGED
    code[lines.stops == lines.starts] = EMPTY
    plain_rows, quoted_rows = np.flatnonzero(code == KEPT), np.flatnonzero(code == QUOTED)
    plain = _plain_frame(text, lines, code == KEPT, layout)
    quoted, quoted_kept, code[quoted_rows] = _quoted_rows(chunk, lines, quoted_rows, layout)
    rows = np.concatenate((plain_rows, quoted_kept)) + offset
    frame = pl.concat([plain, quoted]).with_columns(pl.Series("row", rows, dtype=pl.Int64))
    dropped, first = {}, {}
    for value, reason in REASONS.items():
        where = np.flatnonzero(code == value)
        if len(where):
            dropped[reason], first[reason] = len(where), int(where[0]) + offset
    frame = frame.sort("row") if len(quoted_kept) else frame
    frame = frame.select("row", *layout.indices)
    return RawBatch(frame, dropped, first, _lossy_rows(chunk, lines, code == KEPT))


def csv_jobs(path: Path, member: str | None, layout: CsvLayout) -> Iterator[Callable[[], RawBatch]]:
    """Every data line of a CSV (plain or a zip member), a chunk at a time: the chunk is read
    as the iterator advances, and parsed when its job is called (in any thread)."""
    offset = 0
    try:
        with open_bytes(path, member) as fh:
            chunks = line_chunks(fh, path)
            _, _, first = next(chunks, b"").partition(b"\n")
            for chunk in _nonempty(first, chunks):
                yield partial(_parsed_chunk, path, chunk, offset, layout)
                offset += line_count(chunk)
    except (zipfile.BadZipFile, EOFError, OSError) as exc:
        what = "zip is truncated or corrupt" if member else "cannot be read"
        raise ChunkError(f"{path}: {what}: {exc}") from exc


def _parsed_chunk(path: Path, chunk: bytes, offset: int, layout: CsvLayout) -> RawBatch:
    try:
        return parse_chunk(chunk, offset, layout)
    except pl.exceptions.PolarsError as exc:
        raise ChunkError(f"{path}: malformed CSV after line {offset + 1}: {exc}") from exc


def _nonempty(first: bytes, rest: Iterator[bytes]) -> Iterator[bytes]:
    if first:
        yield first
    yield from rest
