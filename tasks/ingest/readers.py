"""Read one raw AIS file of any supported format into canonical, typed position rows."""

import zipfile
from collections.abc import Iterator
from dataclasses import dataclass, field
from datetime import UTC, datetime, timedelta
from pathlib import Path

import numpy as np
import polars as pl
import pyarrow.parquet as pq

from models.geodesy import KNOT_MPS
from tasks.ingest.csv_chunks import ChunkError, RawBatch, csv_batches
from tasks.ingest.sources import SourceSpec

EARLIEST_TS = datetime(1990, 1, 1)  # earlier or later than tomorrow: not a real AIS time

REQUIRED = ("mmsi", "ts", "lat", "lon")
CANONICAL_SCHEMA = {
    "mmsi": pl.Int64,
    "ts": pl.Datetime("us"),
    "lat": pl.Float64,
    "lon": pl.Float64,
    "sog_kn": pl.Float64,
    "cog_deg": pl.Float64,
    "heading_deg": pl.Float64,
    "ship_type": pl.Int32,
    "kinematics_derived": pl.Boolean,
    "source": pl.String,
    "source_file": pl.String,
}
TRAJ_HEADER_FIELDS = 11
PARQUET_BATCH_ROWS = 1 << 19


class ReadError(ValueError):
    """A file that cannot be read as its source says (truncated, corrupt, wrong columns)."""


@dataclass(frozen=True)
class ParsedPositions:
    """Canonical rows of one input, and what could not be parsed, per reason."""

    frame: pl.DataFrame
    rows_read: int
    unparseable: dict[str, int]
    first_bad: dict[str, tuple[int, str | None]]
    unmapped_ship_types: dict[str, int] = field(default_factory=dict)  # text → rows


@dataclass(frozen=True)
class ParseSummary:
    """What parsing a whole input found, batch after batch (its rows went to a file)."""

    rows_read: int = 0
    rows_written: int = 0
    unparseable: dict[str, int] = field(default_factory=dict)
    first_bad: dict[str, tuple[int, str | None]] = field(default_factory=dict)
    unmapped_ship_types: dict[str, int] = field(default_factory=dict)
    lossy_rows: int = 0

    def add(self, parsed: ParsedPositions, batch: RawBatch) -> "ParseSummary":
        """This summary with one more parsed batch counted in."""
        unparseable, first_bad = dict(self.unparseable), dict(self.first_bad)
        bad, firsts = dict(parsed.unparseable), dict(parsed.first_bad)
        if batch.empty_lines:
            bad["empty_line"], firsts["empty_line"] = batch.empty_lines, (batch.first_empty, "")
        for reason, count in bad.items():
            unparseable[reason] = unparseable.get(reason, 0) + count
            first_bad.setdefault(reason, firsts[reason])
        unmapped = dict(self.unmapped_ship_types)
        for text, count in parsed.unmapped_ship_types.items():
            unmapped[text] = unmapped.get(text, 0) + count
        return ParseSummary(
            self.rows_read + parsed.rows_read + batch.empty_lines,
            self.rows_written + parsed.frame.height,
            unparseable,
            first_bad,
            dict(sorted(unmapped.items(), key=lambda kv: (-kv[1], kv[0]))),
            self.lossy_rows + batch.lossy_rows,
        )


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
    line = raw.decode("utf-8-sig", errors="replace")
    return [field.strip().strip('"') for field in line.rstrip("\r\n").split(delimiter)]


def _csv_member(path: Path, archive: zipfile.ZipFile) -> str:
    members = [n for n in archive.namelist() if n.lower().endswith((".csv", ".txt"))]
    if len(members) != 1:
        raise ReadError(f"{path}: expected one CSV inside the zip, found {members or 'none'}")
    return members[0]


def _header_map(path: Path, header: list[str], spec: SourceSpec) -> dict[str, str]:
    lowered = {h.lower(): h for h in header}
    found: dict[str, str] = {}
    for canonical, names in spec.columns.items():
        match = next((lowered[n.lower()] for n in names if n.lower() in lowered), None)
        if match is not None:
            found[canonical] = match
        elif canonical in REQUIRED or not spec.positions_only and canonical in ("sog", "cog"):
            raise ReadError(
                f"{path}: required column {' or '.join(names)!r} ({canonical}) is missing "
                f"for source {spec.name!r}"
            )
    return found


def raw_batches(path: Path, spec: SourceSpec) -> Iterator[RawBatch]:
    """Raw columns of one input renamed to canonical input names, with a 0-based `row`."""
    if spec.format == "traj":
        yield RawBatch(_read_traj(path))
    elif spec.format == "parquet":
        yield from _parquet_batches(path, spec)
    else:
        columns = _header_map(path, read_csv_header(path, spec.delimiter), spec)
        member = None
        if zipfile.is_zipfile(path):
            with zipfile.ZipFile(path) as archive:
                member = _csv_member(path, archive)
        try:
            yield from csv_batches(path, member, columns, spec.delimiter)
        except ChunkError as exc:
            raise ReadError(str(exc)) from exc


def read_raw(path: Path, spec: SourceSpec) -> pl.DataFrame:
    """All raw rows of one input at once (for small inputs; ingest reads `raw_batches`)."""
    return pl.concat([batch.frame for batch in raw_batches(path, spec)])


def _parquet_batches(path: Path, spec: SourceSpec) -> Iterator[RawBatch]:
    offset = 0
    try:
        parquet = pq.ParquetFile(path)
        columns = _header_map(path, parquet.schema_arrow.names, spec)
        for batch in parquet.iter_batches(PARQUET_BATCH_ROWS, columns=list(columns.values())):
            frame = pl.from_arrow(batch).rename({v: k for k, v in columns.items()})
            yield RawBatch(frame.with_row_index("row", offset=offset).cast({"row": pl.Int64}))
            offset += batch.num_rows
    except ReadError:
        raise
    except Exception as exc:  # pyarrow raises several unrelated types for corrupt files
        raise ReadError(f"{path}: not a readable Parquet file: {exc}") from exc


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


def _number(frame: pl.DataFrame, name: str, dtype: pl.DataType) -> pl.Expr:
    if name not in frame.columns:
        return pl.lit(None, dtype=dtype)
    column = pl.col(name)
    if frame.schema[name] == pl.String:
        column = column.str.strip_chars()
    return column.cast(dtype, strict=False)


def _timestamp(frame: pl.DataFrame, spec: SourceSpec) -> pl.Expr:
    column, dtype = pl.col("ts"), frame.schema["ts"]
    if dtype == pl.String:
        stripped = column.str.strip_chars()
        if spec.timestamp_format:
            parsed = stripped.str.strptime(pl.Datetime("us"), spec.timestamp_format, strict=False)
        else:
            parsed = stripped.str.to_datetime(time_unit="us", strict=False)
    elif isinstance(dtype, pl.Datetime) and dtype.time_zone:
        return column.dt.convert_time_zone("UTC").dt.replace_time_zone(None).cast(pl.Datetime("us"))
    else:
        parsed = column.cast(pl.Datetime("us"), strict=False)
    if spec.timezone != "UTC":
        parsed = parsed.dt.replace_time_zone(
            spec.timezone, ambiguous="earliest", non_existent="null"
        ).dt.convert_time_zone("UTC")
        parsed = parsed.dt.replace_time_zone(None)
    return parsed


def _ship_type(frame: pl.DataFrame, spec: SourceSpec) -> pl.Expr:
    if "ship_type" not in frame.columns:
        return pl.lit(None, dtype=pl.Int32)
    if spec.ship_type_text is not None:
        mapping = dict(spec.ship_type_text)
        return (
            pl.col("ship_type")
            .cast(pl.String)
            .str.strip_chars()
            .replace_strict(mapping, default=None, return_dtype=pl.Int32)
        )
    return _number(frame, "ship_type", pl.Float64).cast(pl.Int32, strict=False)


def unmapped_ship_types(raw: pl.DataFrame, spec: SourceSpec) -> dict[str, int]:
    """Ship-type texts that the source's `ship_type_map` does not know, with their row counts."""
    if spec.ship_type_text is None or "ship_type" not in raw.columns:
        return {}
    texts = raw.select(pl.col("ship_type").cast(pl.String).str.strip_chars().alias("text"))
    unknown = texts.filter(
        pl.col("text").is_not_null()
        & (pl.col("text") != "")
        & ~pl.col("text").is_in(list(spec.ship_type_text))
    )
    counts = unknown.group_by("text").len().sort("len", "text", descending=[True, False])
    return dict(counts.iter_rows())


def _sog_knots(frame: pl.DataFrame, spec: SourceSpec) -> pl.Expr:
    sog = _number(frame, "sog", pl.Float64)
    if spec.sog_unit == "mps":
        return sog / KNOT_MPS
    if spec.sog_unit == "kmh":
        return sog / 1.852
    return sog


def parse_positions(raw: pl.DataFrame, spec: SourceSpec, source_file: str) -> ParsedPositions:
    """Type raw rows into the canonical schema; rows whose keys do not parse are counted."""
    typed = raw.with_columns(
        _number(raw, "mmsi", pl.Int64).alias("mmsi_v"),
        _timestamp(raw, spec).alias("ts_v"),
        _number(raw, "lat", pl.Float64).alias("lat_v"),
        _number(raw, "lon", pl.Float64).alias("lon_v"),
    )
    checks = [(f"bad_{k}", ~pl.col(f"{k}_v").is_finite().fill_null(False)) for k in ("lat", "lon")]
    checks += [  # present but not finite; a missing SOG or COG is allowed
        (f"bad_{k}", ~_number(raw, k, pl.Float64).is_finite().fill_null(True))
        for k in ("sog", "cog")
        if k in raw.columns
    ]
    tomorrow = datetime.now(UTC).replace(tzinfo=None) + timedelta(days=1)
    plausible = pl.col("ts_v").is_between(EARLIEST_TS, tomorrow)
    checks = [
        ("bad_mmsi", pl.col("mmsi_v").is_null()),
        ("bad_ts", pl.col("ts_v").is_null() | ~plausible),
        *checks,
    ]
    reason = pl.when(checks[0][1]).then(pl.lit(checks[0][0]))
    for name, condition in checks[1:]:
        reason = reason.when(condition).then(pl.lit(name))
    typed = typed.with_columns(reason.otherwise(None).alias("reason"))
    bad = typed.filter(pl.col("reason").is_not_null())
    unparseable, first_bad = {}, {}
    for row in bad.group_by("reason").agg(pl.len(), pl.col("row").min()).iter_rows(named=True):
        unparseable[row["reason"]] = row["len"]
        raw_column = row["reason"].removeprefix("bad_")
        value = raw.filter(pl.col("row") == row["row"]).row(0, named=True).get(raw_column)
        first_bad[row["reason"]] = (row["row"], None if value is None else str(value))
    frame = typed.filter(pl.col("reason").is_null()).select(
        pl.col("mmsi_v").alias("mmsi"),
        pl.col("ts_v").alias("ts"),
        pl.col("lat_v").alias("lat"),
        pl.col("lon_v").alias("lon"),
        _sog_knots(raw, spec).alias("sog_kn"),
        _number(raw, "cog", pl.Float64).alias("cog_deg"),
        _number(raw, "heading", pl.Float64).alias("heading_deg"),
        _ship_type(raw, spec).alias("ship_type"),
        pl.lit(False).alias("kinematics_derived"),
        pl.lit(spec.name).alias("source"),
        pl.lit(source_file).alias("source_file"),
    )
    unmapped = unmapped_ship_types(raw, spec)
    return ParsedPositions(
        frame.cast(CANONICAL_SCHEMA), raw.height, unparseable, first_bad, unmapped
    )
