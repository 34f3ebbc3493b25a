"""Type raw rows into canonical positions: numbers, times, ship types, units; count what fails."""

from collections.abc import Mapping
from dataclasses import dataclass, field
from datetime import UTC, datetime, timedelta
from pathlib import Path

import polars as pl

from models.geodesy import KNOT_MPS
from tasks.ingest.csv_chunks import RawBatch
from tasks.ingest.sources import SourceSpec

EARLIEST_TS = datetime(1990, 1, 1)  # earlier or later than tomorrow: not a real AIS time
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
        for reason, lines in batch.dropped.items():
            bad[reason], firsts[reason] = lines, (batch.first_dropped[reason], None)
        for reason, count in bad.items():
            unparseable[reason] = unparseable.get(reason, 0) + count
            first_bad.setdefault(reason, firsts[reason])
        unmapped = dict(self.unmapped_ship_types)
        for text, count in parsed.unmapped_ship_types.items():
            unmapped[text] = unmapped.get(text, 0) + count
        return ParseSummary(
            self.rows_read + parsed.rows_read + sum(batch.dropped.values()),
            self.rows_written + parsed.frame.height,
            unparseable,
            first_bad,
            dict(sorted(unmapped.items(), key=lambda kv: (-kv[1], kv[0]))),
            self.lossy_rows + batch.lossy_rows,
        )


MISSING_TEXTS = ("", "na", "nan", "null")  # how pandas, R and DuckDB write a missing value


def _missing_as_null(text: pl.Expr) -> pl.Expr:
    """Stripped text with `NA`, `NaN`, `NULL` and empty (any case) as null."""
    return pl.when(text.str.to_lowercase().is_in(MISSING_TEXTS)).then(None).otherwise(text)


def _number(frame: pl.DataFrame, name: str, dtype: pl.DataType) -> pl.Expr:
    if name not in frame.columns:
        return pl.lit(None, dtype=dtype)
    column, kind = pl.col(name), frame.schema[name]
    if kind == pl.String:
        column = _missing_as_null(column.str.strip_chars())
    if kind.is_float():
        column = column.fill_nan(None)  # a NaN is a missing value, as `NA` is
    if kind.is_decimal():
        column, kind = column.cast(pl.Float64), pl.Float64
    if dtype.is_integer() and kind.is_float():  # 212911000.7 is no MMSI: not truncated
        return pl.when(column == column.round()).then(column.cast(dtype, strict=False))
    return column.cast(dtype, strict=False)


ISO_NAIVE = ("%Y-%m-%dT%H:%M:%S%.f", "%Y-%m-%dT%H:%M")
ISO_OFFSET = "%Y-%m-%dT%H:%M:%S%.f%:z"


def _timestamp(frame: pl.DataFrame, spec: SourceSpec) -> pl.Expr:
    column, dtype = pl.col("ts"), frame.schema["ts"]
    offset = None  # times that say their own offset: already UTC, whatever the source's zone
    if dtype == pl.String:
        text = column.str.strip_chars()
        if spec.timestamp_format:
            parsed = _formatted(text, spec.timestamp_format)
        else:
            parsed, offset = _iso8601(text)
    elif isinstance(dtype, pl.Datetime) and dtype.time_zone:
        return column.dt.convert_time_zone("UTC").dt.replace_time_zone(None).cast(pl.Datetime("us"))
    else:
        parsed = column.cast(pl.Datetime("us"), strict=False)
    if spec.timezone != "UTC":
        parsed = parsed.dt.replace_time_zone(
            spec.timezone, ambiguous="earliest", non_existent="null"
        ).dt.convert_time_zone("UTC")
        parsed = parsed.dt.replace_time_zone(None)
    return parsed if offset is None else pl.coalesce(offset, parsed)


def _formatted(text: pl.Expr, fmt: str) -> pl.Expr:
    """Times in `fmt`; a format with `T` between date and time also reads a space there, as
    ISO 8601 / RFC 3339 allow and pandas, R and DuckDB write."""
    parsed = text.str.strptime(pl.Datetime("us"), fmt, strict=False)
    if "%dT%H" not in fmt:
        return parsed
    spaced = text.str.strptime(pl.Datetime("us"), fmt.replace("%dT%H", "%d %H"), strict=False)
    return pl.coalesce(parsed, spaced)


def _iso8601(text: pl.Expr) -> tuple[pl.Expr, pl.Expr]:
    """ISO 8601 times (`T` or a space, seconds' fraction optional): those without an offset,
    and those with `Z` or `±hh:mm`, converted to UTC."""
    iso = text.str.replace(r"^(\d{4}-\d{2}-\d{2}) ", "${1}T").str.replace(r"[Zz]$", "+00:00")
    naive = [iso.str.strptime(pl.Datetime("us"), f, strict=False) for f in ISO_NAIVE]
    aware = iso.str.strptime(pl.Datetime("us"), ISO_OFFSET, strict=False)
    utc = aware.dt.convert_time_zone("UTC").dt.replace_time_zone(None)
    return pl.coalesce(*naive), utc


def _ship_type(frame: pl.DataFrame, spec: SourceSpec) -> pl.Expr:
    if "ship_type" not in frame.columns:
        return pl.lit(None, dtype=pl.Int32)
    if spec.ship_type_text is not None:
        mapping = dict(spec.ship_type_text)
        text = _missing_as_null(pl.col("ship_type").cast(pl.String).str.strip_chars())
        return text.replace_strict(mapping, default=None, return_dtype=pl.Int32)
    return _number(frame, "ship_type", pl.Float64).cast(pl.Int32, strict=False)


def unmapped_ship_types(raw: pl.DataFrame, spec: SourceSpec) -> dict[str, int]:
    """Ship-type texts that the source's `ship_type_map` does not know, with their row counts."""
    if spec.ship_type_text is None or "ship_type" not in raw.columns:
        return {}
    text = _missing_as_null(pl.col("ship_type").cast(pl.String).str.strip_chars())
    texts = raw.select(text.alias("text"))
    unknown = texts.filter(
        pl.col("text").is_not_null() & ~pl.col("text").is_in(list(spec.ship_type_text))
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


def _checks(raw: pl.DataFrame) -> list[tuple[str, pl.Expr]]:
    """(reason, condition) for each way a row fails to parse, in the order they are reported."""
    finite = [(f"bad_{k}", ~pl.col(f"{k}_v").is_finite().fill_null(False)) for k in ("lat", "lon")]
    finite += [  # present but not finite; a missing SOG or COG is allowed
        (f"bad_{k}", ~_number(raw, k, pl.Float64).is_finite().fill_null(True))
        for k in ("sog", "cog")
        if k in raw.columns
    ]
    tomorrow = datetime.now(UTC).replace(tzinfo=None) + timedelta(days=1)
    plausible = pl.col("ts_v").is_between(EARLIEST_TS, tomorrow)
    return [
        ("bad_mmsi", pl.col("mmsi_v").is_null()),
        ("bad_ts", pl.col("ts_v").is_null() | ~plausible),
        *finite,
    ]


def _failures(
    raw: pl.DataFrame, typed: pl.DataFrame
) -> tuple[dict[str, int], dict[str, tuple[int, str | None]]]:
    """Rows per failure reason, and the first failing row of each with its raw value."""
    bad = typed.filter(pl.col("reason").is_not_null())
    unparseable, first_bad = {}, {}
    for row in bad.group_by("reason").agg(pl.len(), pl.col("row").min()).iter_rows(named=True):
        unparseable[row["reason"]] = row["len"]
        raw_column = row["reason"].removeprefix("bad_")
        value = None
        if raw_column in raw.columns:  # as text: a damaged time may be no Python datetime
            first = raw.filter(pl.col("row") == row["row"]).select(
                pl.col(raw_column).cast(pl.String)
            )
            value = first.item(0, 0)
        first_bad[row["reason"]] = (row["row"], value)
    return unparseable, first_bad


def parse_positions(raw: pl.DataFrame, spec: SourceSpec, source_file: str) -> ParsedPositions:
    """Type raw rows into the canonical schema; rows whose keys do not parse are counted."""
    typed = raw.with_columns(
        _number(raw, "mmsi", pl.Int64).alias("mmsi_v"),
        _timestamp(raw, spec).alias("ts_v"),
        _number(raw, "lat", pl.Float64).alias("lat_v"),
        _number(raw, "lon", pl.Float64).alias("lon_v"),
    )
    checks = _checks(raw)
    reason = pl.when(checks[0][1]).then(pl.lit(checks[0][0]))
    for name, condition in checks[1:]:
        reason = reason.when(condition).then(pl.lit(name))
    typed = typed.with_columns(reason.otherwise(None).alias("reason"))
    unparseable, first_bad = _failures(raw, typed)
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


def unmapped_warning(path: Path, source: str, unmapped: Mapping[str, int]) -> str:
    """What to say when ship-type texts were not in the source's `ship_type_map`."""
    if not unmapped:
        return ""
    named = ", ".join(f"{text!r} ({rows:,})" for text, rows in list(unmapped.items())[:8])
    more = f" and {len(unmapped) - 8} more" if len(unmapped) > 8 else ""
    return (
        f"{path.name}: {sum(unmapped.values()):,} rows have ship-type texts not in "
        f"[sources.{source}] ship_type_map, stored as no ship type (a ship-type filter drops "
        f"them): {named}{more}"
    )
