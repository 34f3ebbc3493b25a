"""Read one raw AIS file of any supported format, as checked containers and raw row batches."""

import csv
import re
import zipfile
from collections.abc import Callable, Iterator
from functools import partial
from pathlib import Path

import numpy as np
import polars as pl
import pyarrow as pa
import pyarrow.parquet as pq

from tasks.ingest.csv_chunks import ChunkError, CsvLayout, RawBatch, csv_jobs
from tasks.ingest.sources import SourceSpec, header_key

REQUIRED = ("mmsi", "ts", "lat", "lon")
TRAJ_HEADER_FIELDS = 11
PARQUET_BATCH_ROWS = 1 << 19


class ReadError(ValueError):
    """A file that cannot be read as its source says (truncated, corrupt, wrong columns)."""


MAX_EXPANSION = 100  # AIS CSV text zips 8–20×; far more is a bomb or not a dump
MAGIC = {b"PK\x03\x04": "zip", b"PK\x05\x06": "zip", b"\x1f\x8b": "gzip", b"PAR1": "parquet"}


def content_kind(path: Path) -> str:
    """What the first bytes say a file is: zip, gzip, parquet, text or binary (NUL bytes)."""
    with path.open("rb") as fh:
        head = fh.read(4096)
    kind = next((kind for magic, kind in MAGIC.items() if head.startswith(magic)), "text")
    return "binary" if kind == "text" and b"\x00" in head else kind


def check_container(path: Path) -> str:
    """The file's kind by content; refuses, naming the file, what cannot be read as it is."""
    kind = content_kind(path)
    suffix = path.suffix.lower()
    if kind == "binary":
        raise ReadError(f"{path}: binary content (NUL bytes), not UTF-8 CSV or tracktable text")
    if kind == "gzip":
        raise ReadError(f"{path}: gzip-compressed, which ingest does not read; gunzip it first")
    if kind == "zip":
        if suffix in (".traj", ".parquet"):
            raise ReadError(f"{path}: a zip archive named {suffix}; rename it .zip")
        try:
            with zipfile.ZipFile(path) as archive:
                infos = archive.infolist()
        except (zipfile.BadZipFile, EOFError, OSError) as exc:
            raise ReadError(f"{path}: a truncated or corrupt zip archive ({exc})") from exc
        if any(info.flag_bits & 0x1 for info in infos):
            raise ReadError(f"{path}: an encrypted zip archive; decrypt it first")
        packed, unpacked = sum(i.compress_size for i in infos), sum(i.file_size for i in infos)
        if unpacked > MAX_EXPANSION * max(packed, 1) and unpacked > 1 << 20:
            raise ReadError(
                f"{path}: expands {unpacked / max(packed, 1):,.0f}× ({unpacked / 1e6:,.0f} MB), "
                f"more than an AIS dump's text does (≤ {MAX_EXPANSION}×); not ingested"
            )
    elif suffix == ".zip":
        raise ReadError(f"{path}: named .zip but not a zip archive (truncated or corrupt)")
    if kind == "parquet" and suffix != ".parquet":
        raise ReadError(
            f"{path}: a Parquet file named {suffix or 'without a suffix'}; rename it .parquet"
        )
    return kind


def read_csv_header(path: Path, delimiter: str = ",") -> list[str]:
    """The header fields of a CSV, plain or the first CSV inside a zip."""
    try:
        if zipfile.is_zipfile(path):
            with zipfile.ZipFile(path) as archive, archive.open(_csv_member(path, archive)) as fh:
                raw = fh.readline(1 << 16)
        else:
            with path.open("rb") as fh:
                raw = fh.readline(1 << 16)
    except (zipfile.BadZipFile, OSError, EOFError, RuntimeError) as exc:
        raise ReadError(f"{path}: cannot read the header: {exc}") from exc
    line = raw.decode("utf-8-sig", errors="replace").rstrip("\r\n")
    try:
        fields = next(csv.reader([line], delimiter=delimiter), [])
    except csv.Error:  # an unbalanced quote in the header: its fields as they stand
        fields = line.split(delimiter)
    return [field.strip() for field in fields]


def _csv_member(path: Path, archive: zipfile.ZipFile) -> str:
    members = [n for n in archive.namelist() if n.lower().endswith((".csv", ".txt"))]
    if len(members) != 1:
        raise ReadError(f"{path}: expected one CSV inside the zip, found {members or 'none'}")
    return members[0]


def _header_map(path: Path, header: list[str], spec: SourceSpec) -> dict[str, int]:
    """The field index of each canonical input the header holds; a required one missing, or
    one named twice, refuses the file."""
    keys = [header_key(name) for name in header]
    found: dict[str, int] = {}
    for canonical, names in spec.columns.items():
        wanted = {header_key(name) for name in names}
        hits = [i for i, key in enumerate(keys) if key in wanted]
        if len(hits) > 1:
            named = " and ".join(f"{header[i]!r} (field {i + 1})" for i in hits)
            raise ReadError(
                f"{path}: the header has {named}, both read as {canonical}; which one holds "
                "it is not known, so nothing is read: keep one"
            )
        if hits:
            found[canonical] = hits[0]
        elif canonical in REQUIRED or not spec.positions_only and canonical in ("sog", "cog"):
            raise ReadError(
                f"{path}: required column {' or '.join(names)!r} ({canonical}) is missing "
                f"for source {spec.name!r}"
            )
    return found


def raw_batch_jobs(path: Path, spec: SourceSpec) -> Iterator[Callable[[], RawBatch]]:
    """One input's raw rows as jobs, each one batch when called (in any thread): canonical
    input names and a 0-based `row`; a CSV chunk is read as the iterator advances, parsed by
    its job."""
    if spec.format == "traj":
        yield partial(_ready, RawBatch(_read_traj(path)))
    elif spec.format == "parquet":
        yield from (partial(_ready, batch) for batch in _parquet_batches(path, spec))
    else:
        header = read_csv_header(path, spec.delimiter)
        layout = CsvLayout(len(header), _header_map(path, header, spec), spec.delimiter)
        member = None
        if zipfile.is_zipfile(path):
            with zipfile.ZipFile(path) as archive:
                member = _csv_member(path, archive)
        try:
            yield from (partial(_read_error_of, job) for job in csv_jobs(path, member, layout))
        except ChunkError as exc:
            raise ReadError(str(exc)) from exc


def _ready(batch: RawBatch) -> RawBatch:
    return batch


def _read_error_of(job: Callable[[], RawBatch]) -> RawBatch:
    try:
        return job()
    except ChunkError as exc:
        raise ReadError(str(exc)) from exc


def raw_batches(path: Path, spec: SourceSpec) -> Iterator[RawBatch]:
    """Raw columns of one input renamed to canonical input names, with a 0-based `row`."""
    for job in raw_batch_jobs(path, spec):
        yield job()


def read_raw(path: Path, spec: SourceSpec) -> pl.DataFrame:
    """All raw rows of one input at once (for small inputs; ingest reads `raw_batches`)."""
    return pl.concat([batch.frame for batch in raw_batches(path, spec)])


def _parquet_batches(path: Path, spec: SourceSpec) -> Iterator[RawBatch]:
    offset = 0
    try:
        parquet = pq.ParquetFile(path, page_checksum_verification=True)
        schema = parquet.schema_arrow
        indices = _header_map(path, schema.names, spec)
        check_parquet_types(path, schema, indices)
        columns = {canonical: schema.names[i] for canonical, i in indices.items()}
        for batch in parquet.iter_batches(PARQUET_BATCH_ROWS, columns=list(columns.values())):
            frame = pl.from_arrow(batch).rename({v: k for k, v in columns.items()})
            yield RawBatch(frame.with_row_index("row", offset=offset).cast({"row": pl.Int64}))
            offset += batch.num_rows
    except ReadError:
        raise
    except Exception as exc:  # pyarrow raises several unrelated types for corrupt files
        raise ReadError(f"{path}: not a readable Parquet file: {exc}") from exc


def _fits(canonical: str, kind: pa.DataType) -> bool:
    """Whether a Parquet column of type `kind` can hold the canonical input `canonical`."""
    if pa.types.is_dictionary(kind):
        kind = kind.value_type
    text = pa.types.is_string(kind) or pa.types.is_large_string(kind)
    if canonical == "ts":
        return text or pa.types.is_timestamp(kind)
    number = pa.types.is_integer(kind) or pa.types.is_floating(kind)
    return text or number or pa.types.is_decimal(kind)


def check_parquet_types(path: Path, schema: pa.Schema, indices: dict[str, int]) -> None:
    """Refuse, naming the column and its type, a mapped column no cast could read rightly."""
    for canonical, i in indices.items():
        column = schema.field(i)
        if not _fits(canonical, column.type):
            expected = "a timestamp or text" if canonical == "ts" else "a number or text"
            raise ReadError(
                f"{path}: column {column.name!r} ({canonical}) is of type {column.type}; "
                f"expected {expected}"
            )


def _read_traj(path: Path) -> pl.DataFrame:
    """Tracktable text: one trajectory per line, 11 header fields then (mmsi, time, lon, lat)."""
    chunks: list[list[str]] = []
    try:
        return _parse_traj(path, chunks)
    except UnicodeDecodeError as exc:
        raise ReadError(
            f"{path}: not tracktable text (binary content at byte {exc.start})"
        ) from exc


def _parse_traj(path: Path, chunks: list[list[str]]) -> pl.DataFrame:
    with path.open(encoding="utf-8") as fh:
        for number, line in enumerate(fh, start=1):
            fields = line.rstrip("\r\n").split(",")
            if not line.strip():
                continue
            try:
                n_points = int(fields[3])
            except (IndexError, ValueError):
                n_points = -1
            points = fields[TRAJ_HEADER_FIELDS:]
            if fields[0] != "*T*" or n_points < 0 or len(points) != 4 * n_points:
                raise ReadError(f"{path}: line {number} is not a tracktable trajectory record")
            chunks.append(points)
    flat = np.array([f for chunk in chunks for f in chunk], dtype=object).reshape(-1, 4)
    return pl.DataFrame(
        {name: flat[:, i].astype(str) for i, name in enumerate(("mmsi", "ts", "lon", "lat"))},
        schema={name: pl.String for name in ("mmsi", "ts", "lon", "lat")},
    ).with_row_index("row")


ROW_INDEX_NAMES = re.compile(r"^(|Unnamed: ?\d+|\.\.\.1|__index_level_\d+__)$")


def row_index_warning(path: Path, spec: SourceSpec) -> str:
    """A warning naming an unnamed leading column (the row index R's `write.csv` and pandas'
    `to_csv` write), which is ignored; empty when there is none."""
    if spec.format == "csv":
        names = read_csv_header(path, spec.delimiter)
    elif spec.format == "parquet":
        names = pq.ParquetFile(path).schema_arrow.names
    else:
        return ""
    mapped = {header_key(n) for names_ in spec.columns.values() for n in names_}
    first = names[0].strip() if names else None
    if first is None or not ROW_INDEX_NAMES.match(first) or header_key(first) in mapped:
        return ""
    what = "has no name (a row index a re-export wrote), ignored"
    return f"{path}: its first column {names[0]!r} {what}"
