"""MarineCadastre-layout month files made from real days: shifted in time, MMSIs remapped."""

import calendar
import io
import zipfile
from datetime import datetime, timedelta
from pathlib import Path

import polars as pl

NOAA_COLUMNS = (
    "MMSI",
    "BaseDateTime",
    "LAT",
    "LON",
    "SOG",
    "COG",
    "Heading",
    "VesselName",
    "IMO",
    "CallSign",
    "VesselType",
)
VALID_LOW, VALID_SPAN = 201_000_000, 575_000_000  # the MMSIs cleaning accepts
MMSI_STRIDE = 7_919_333  # copy k of a vessel is k strides further on, within the valid range
TIME_FORMAT = "%Y-%m-%dT%H:%M:%S"
NOAA_EXPORT = """
select mmsi as MMSI, ts as BaseDateTime, lat as LAT, lon as LON, sog_kn as SOG, cog_deg as COG,
    heading_deg as Heading, '' as VesselName, '' as IMO, '' as CallSign, ship_type as VesselType
from stg_positions order by ts, mmsi
"""


def read_noaa(path: Path) -> pl.DataFrame:
    """A MarineCadastre CSV (or a zip of one) as text columns, MMSI and time parsed."""
    path = Path(path)
    if path.suffix == ".zip":
        with zipfile.ZipFile(path) as archive:
            data = archive.read(archive.namelist()[0])
    else:
        data = path.read_bytes()
    frame = pl.read_csv(data, infer_schema=False)
    return frame.with_columns(
        pl.col("MMSI").cast(pl.Int64), pl.col("BaseDateTime").str.to_datetime(TIME_FORMAT)
    )


def shifted(frame: pl.DataFrame, days: int, copy: int) -> pl.DataFrame:
    """The day moved by `days`; valid MMSIs moved `copy` strides on (copy 0: unchanged)."""
    valid = pl.col("MMSI").is_between(VALID_LOW, VALID_LOW + VALID_SPAN - 1)
    moved = VALID_LOW + (pl.col("MMSI") - VALID_LOW + copy * MMSI_STRIDE) % VALID_SPAN
    return frame.with_columns(
        pl.when(valid).then(moved).otherwise(pl.col("MMSI")).alias("MMSI"),
        pl.col("BaseDateTime") + timedelta(days=days),
    )


def write_month(frame: pl.DataFrame, out: Path, month: str, rows: int) -> int:
    """A zip of one CSV for `month`: `rows` rows of copies of `frame` (a day, the last copy cut
    short) spread over its days, written one copy at a time (the file is never held whole)."""
    first = datetime.strptime(month, "%Y-%m")
    days = calendar.monthrange(first.year, first.month)[1]
    day = frame["BaseDateTime"].min().replace(hour=0, minute=0, second=0, microsecond=0)
    copies, written = -(-rows // max(frame.height, 1)), 0
    name = f"AIS_{month.replace('-', '_')}.csv"
    options = {"compression": zipfile.ZIP_DEFLATED, "compresslevel": 1}
    with (
        zipfile.ZipFile(out, "w", **options) as archive,
        archive.open(name, "w", force_zip64=True) as stream,
    ):
        for copy in range(copies):
            offset = (first + timedelta(days=copy % days) - day).days
            part = shifted(frame.head(rows - written), offset, copy).select(NOAA_COLUMNS)
            buffer = io.BytesIO()
            part.write_csv(buffer, include_header=copy == 0, datetime_format=TIME_FORMAT)
            stream.write(buffer.getvalue())
            written += part.height
    return written


def write_shifted(frame: pl.DataFrame, out: Path, days: int) -> Path:
    """A zip of one MarineCadastre CSV: `frame` moved by `days`, MMSIs as they are."""
    buffer = io.BytesIO()
    shifted(frame, days, 0).select(NOAA_COLUMNS).write_csv(buffer, datetime_format=TIME_FORMAT)
    with zipfile.ZipFile(out, "w", compression=zipfile.ZIP_DEFLATED) as archive:
        archive.writestr(f"{Path(out).stem}.csv", buffer.getvalue())
    return Path(out)


def archive_as_noaa(data_dir: Path) -> pl.DataFrame:
    """A data dir's archived positions in MarineCadastre columns (derived SOG/COG as reported)."""
    from tasks import warehouse

    with warehouse.connect(data_dir, read_only=True) as con:
        return pl.from_arrow(con.sql(NOAA_EXPORT).to_arrow_table())
