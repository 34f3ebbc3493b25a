"""Reading each source format into canonical rows: headers, times, units, ship types."""

from pathlib import Path

import polars as pl
import pytest

from tasks.config import SourceMapping
from tasks.ingest.parsing import parse_positions
from tasks.ingest.readers import ReadError, read_csv_header, read_raw
from tasks.ingest.sources import DMA, NOAA, SourceError, resolve_spec, spec_from_mapping

NOAA_2023 = (
    "MMSI,BaseDateTime,LAT,LON,SOG,COG,Heading,VesselName,IMO,CallSign,VesselType,Status,"
    "Length,Width,Draft,Cargo,TransceiverClass\n"
    "367000140,2023-01-01T00:00:05,40.64,-74.07,10.0,-60.6,511,X,,,70,0,94,21,,69,B\n"
)
NOAA_2020 = (
    "BaseDateTime,LON,LAT,MMSI,SOG,COG,Heading,VesselName,IMO,CallSign,VesselType,Status,"
    "Length,Width,Draft,Cargo,TranscieverClass\n"
    "2020-06-30T00:00:00,-74.07157,40.64409,367000140,0.0,-60.6,246.0,S,,,60.0,0.0,94,21,,69,B\n"
)


def read(path: Path, spec, tmp_path: Path):
    return parse_positions(read_raw(path, spec), spec, str(path))


@pytest.mark.parametrize("text", [NOAA_2023, NOAA_2020])
def test_noaa_headers_of_any_year_are_detected_and_mapped(tmp_path, text):
    path = tmp_path / "AIS.csv"
    path.write_text(text)
    spec = resolve_spec(path, read_csv_header(path), None, {})
    assert spec is NOAA
    parsed = read(path, spec, tmp_path)
    got = parsed.frame.row(0, named=True)
    assert got["mmsi"] == 367000140 and got["cog_deg"] == -60.6 and got["lat"] > 40.6
    assert got["ship_type"] in (60, 70)


def test_dma_text_ship_types_and_day_first_timestamps(dma_zip, tmp_path):
    spec = resolve_spec(dma_zip, read_csv_header(dma_zip), None, {})
    assert spec is DMA
    parsed = read(dma_zip, spec, tmp_path)
    assert parsed.rows_read == 102_667 and parsed.unparseable == {}
    frame = parsed.frame
    assert frame["ts"].min().isoformat() == "2022-11-01T09:05:36"
    wilson = frame.filter(pl.col("mmsi") == 314216000)["ship_type"].unique().to_list()
    assert wilson == [70]
    assert frame["sog_kn"].null_count() > 1_000  # missing SOG stays null, not dropped


def test_user_mapping_converts_zone_and_units(tmp_path):
    path = tmp_path / "other.csv"
    path.write_text(
        "id;when;y;x;speed;course;kind\n219000001;2022-07-01 12:00;55.0;8.0;5.0;10;Cargo\n"
    )
    mapping = SourceMapping(
        columns={
            "mmsi": "id",
            "ts": "when",
            "lat": "y",
            "lon": "x",
            "sog": "speed",
            "cog": "course",
            "ship_type": "kind",
        },
        timestamp_format="%Y-%m-%d %H:%M",
        timezone="Europe/Copenhagen",
        sog_unit="mps",
        ship_type_map={"Cargo": 70},
        delimiter=";",
    )
    spec = spec_from_mapping("harbour", mapping)
    got = read(path, spec, tmp_path).frame.row(0, named=True)
    assert got["ts"].isoformat() == "2022-07-01T10:00:00"  # CEST is UTC+2
    assert got["sog_kn"] == pytest.approx(5.0 * 3600 / 1852)
    assert got["ship_type"] == 70 and got["source"] == "harbour"


def test_missing_required_column_names_file_and_column(tmp_path):
    path = tmp_path / "broken.csv"
    path.write_text(NOAA_2023.replace("LAT,", "LATITUDE,"))
    with pytest.raises(ReadError, match=r"broken\.csv.*'LAT'"):
        read(path, NOAA, tmp_path)


def test_unparseable_rows_are_counted_with_the_first_line(tmp_path):
    path = tmp_path / "bad.csv"
    lines = NOAA_2023.splitlines()
    body = [lines[1]] * 3 + [lines[1].replace("2023-01-01T00:00:05", "yesterday")]
    path.write_text("\n".join([lines[0], *body]) + "\n")
    parsed = read(path, NOAA, tmp_path)
    assert parsed.unparseable == {"bad_ts": 1}
    assert parsed.first_bad["bad_ts"] == (3, "yesterday")
    assert parsed.frame.height == 3


def test_unknown_header_asks_for_a_source(tmp_path):
    path = tmp_path / "mystery.csv"
    path.write_text("a,b,c\n1,2,3\n")
    with pytest.raises(SourceError, match="--source"):
        resolve_spec(path, read_csv_header(path), None, {})


def test_small_chunks_read_the_same_rows_and_lines_as_one(noaa_hour, tmp_path, monkeypatch):
    from tasks.ingest import csv_chunks

    whole = read_raw(noaa_hour, NOAA)
    lines = noaa_hour.read_bytes().split(b"\n")
    lines[5000] = lines[5000].replace(b"2020-06-30T", b"30/06/2020 ")  # data line 5000
    lines.insert(7000, b"")
    broken = tmp_path / "broken.csv"
    broken.write_bytes(b"\n".join(lines))
    monkeypatch.setattr(csv_chunks, "CHUNK_BYTES", 4096)  # ~40 rows a chunk
    assert read_raw(noaa_hour, NOAA).equals(whole)
    parsed = parse_positions(read_raw(broken, NOAA), NOAA, broken.name)
    assert parsed.first_bad["bad_ts"][0] == 4999  # 0-based data line: file line 5001
    assert parsed.frame.height == whole.height - 1
