"""Hostile dumps: CSVs made from a real MarineCadastre hour, and the accounting of their lines;
canonical Parquet files with one column bent."""

import io
import json
import zipfile
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import pyarrow as pa
import pyarrow.parquet as pq

from tasks.samples import sample_dir

NOAA = sample_dir() / "NYHarbor_2020_06_30_first_hour.csv"
LINES = NOAA.read_text().splitlines()
HEADER, ROWS = LINES[0], LINES[1:1001]  # 1,000 real rows
NAMES = HEADER.split(",")


def _with(row: str, column: str, value: str) -> str:
    fields = row.split(",")
    fields[NAMES.index(column)] = value
    return ",".join(fields)


def _rows(change: Callable[[int, str], str | list[str]]) -> list[str]:
    out: list[str] = []
    for i, row in enumerate(ROWS):
        changed = change(i, row)
        out += changed if isinstance(changed, list) else [changed]
    return out


def _text(lines: list[str], header: str = HEADER, end: str = "\n") -> bytes:
    return (end.join([header, *lines]) + end).encode()


def _quoted(row: str) -> str:
    return ",".join('"' + field.replace('"', '""') + '"' for field in row.split(","))


def _zipped(data: bytes) -> bytes:
    buffer = io.BytesIO()
    with zipfile.ZipFile(buffer, "w", compression=zipfile.ZIP_DEFLATED) as archive:
        archive.writestr("AIS_2020_06_30.csv", data)
    return buffer.getvalue()


def _names(changes: dict[int, str]) -> list[str]:
    return _rows(lambda i, row: _with(row, "VesselName", changes[i]) if i in changes else row)


EMPTY_AFTER = (1, 100, 300, 600, 900)
CASES: dict[str, bytes] = {
    "stray_quotes_in_names.csv": _text(_names({9: 'BIG "JOE', 499: 'O"NEIL'})),
    "quoted_names_with_commas.csv": _text(_names({3: '"SMITH, JOHN"', 40: '"A ""B"" C"'})),
    "every_field_quoted.csv": _text([_quoted(r) for r in ROWS], _quoted(HEADER)),
    "unbalanced_quotes.csv": _text(_names({k: '"NEVER CLOSED' for k in (5, 50, 500)})),
    "ragged_every_other_row.csv": _text(_rows(lambda i, r: r + ",extra" if i % 2 else r)),
    "ragged_field_in_the_middle.csv": _text(
        _rows(lambda i, r: r.replace(",", ",x,", 1) if i % 2 else r)
    ),
    "a_few_ragged_rows.csv": _text(
        _rows(lambda i, r: r.replace(",", ",x,", 1) if i % 200 == 7 else r)
    ),
    "five_empty_lines.csv": _text(_rows(lambda i, r: [r, ""] if i in EMPTY_AFTER else r)),
    "blank_space_lines.csv": _text(_rows(lambda i, r: [r, "   "] if i in (10, 20) else r)),
    "crlf_line_ends.csv": _text(ROWS, end="\r\n"),
    "no_final_line_end.csv": _text(ROWS)[:-1],
    "byte_order_mark.csv": b"\xef\xbb\xbf" + _text(ROWS),
    "zip_named.csv": _zipped(_text(ROWS)),
    "two_lat_columns.csv": _text(
        [r + "," + r.split(",")[NAMES.index("LAT")] for r in ROWS], HEADER + ",LAT"
    ),
}
REFUSED = {  # case → what its one error line says
    "ragged_every_other_row.csv": "lines have another number of fields than the header",
    "ragged_field_in_the_middle.csv": "lines have another number of fields than the header",
    "two_lat_columns.csv": "both read as lat; which one holds it is not known",
}
STORED = {  # case → rows stored and lines counted per reason, when it is ingested
    "stray_quotes_in_names.csv": (1000, {}),
    "quoted_names_with_commas.csv": (1000, {}),
    "every_field_quoted.csv": (1000, {}),
    "unbalanced_quotes.csv": (997, {"unbalanced_quote": 3}),
    "a_few_ragged_rows.csv": (995, {"ragged": 5}),
    "five_empty_lines.csv": (1000, {"empty_line": 5}),
    "blank_space_lines.csv": (1000, {"ragged": 2}),
    "crlf_line_ends.csv": (1000, {}),
    "no_final_line_end.csv": (1000, {}),
    "byte_order_mark.csv": (1000, {}),
    "zip_named.csv": (1000, {}),
}


def data_lines(content: bytes) -> int:
    """The lines after the header of a CSV (or of the one CSV in a zip), the last one counted
    whether or not a line end closes it."""
    if content.startswith(b"PK"):
        with zipfile.ZipFile(io.BytesIO(content)) as archive:
            content = archive.read(archive.namelist()[0])
    return content.count(b"\n") + (not content.endswith(b"\n")) - 1


@dataclass(frozen=True)
class Accounting:
    """Where the data lines of one ingested input went, from its manifest row."""

    lines: int
    stored: int
    counted: dict[str, int]

    @property
    def balanced(self) -> bool:
        """Every line a stored row or a counted reason, none lost or made twice."""
        return self.stored + sum(self.counted.values()) == self.lines


def accounting(data_dir: Path, content: bytes) -> Accounting:
    """The manifest's account of the newest input in `data_dir` against the file's lines."""
    from tasks import warehouse

    with warehouse.connect(data_dir, read_only=True) as con:
        stored, unparseable = con.execute(
            "select rows_written, unparseable from ingest_manifest order by ingested_at desc limit 1"
        ).fetchall()[0]
    return Accounting(data_lines(content), stored, json.loads(unparseable))


def canonical(**columns) -> pa.Table:
    """A canonical Parquet table of 200 rows, with `columns` replaced."""
    n = 200
    base = {
        "mmsi": pa.array([367000140] * n, pa.int64()),
        "ts": pa.array(
            [1_593_475_200_000_000 + 60_000_000 * i for i in range(n)], pa.timestamp("us")
        ),
        "lat": pa.array([40.6] * n),
        "lon": pa.array([-74.0] * n),
        "sog_kn": pa.array([5.0] * n),
        "cog_deg": pa.array([90.0] * n),
    }
    return pa.table(base | {name: values for name, values in columns.items()})


def corrupted_in_the_middle() -> bytes:
    """A Parquet file with page checksums whose data pages have a flipped byte halfway."""
    sink = io.BytesIO()
    pq.write_table(canonical(), sink, write_page_checksum=True, compression="none")
    raw = bytearray(sink.getvalue())
    raw[len(raw) // 3] ^= 0xFF
    return bytes(raw)
