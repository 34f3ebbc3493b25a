"""Ingest refusals: ambiguous headers, unmapped ship types, implausible values, a locked or full disk."""

import subprocess
import sys

import pytest

from tasks import warehouse
from tasks.ingest.files import ingest_file
from tests.tasks.ingest.ingesting import CONFIG, ingest, snapshot


def test_a_header_fitting_two_declared_sources_is_refused_naming_both(tmp_path):
    from tasks.config import SourceMapping
    from tasks.ingest.files import declared_source
    from tasks.ingest.sources import SourceError

    dump = tmp_path / "mine.csv"
    dump.write_text("boat,time,y,x,name\n1,2020-12-08 10:00:00,40.6,-74.0,Ø\n")
    columns = {"mmsi": "boat", "ts": "time", "lat": "y", "lon": "x"}
    one = SourceMapping(columns=columns)
    other = SourceMapping(columns=columns | {"lat": "Y"})  # header matching ignores case
    assert declared_source(dump, {"fjord": one}) == "fjord"
    assert declared_source(dump, {"fjord": SourceMapping(columns=columns | {"lat": "lat"})}) is None
    with pytest.raises(SourceError, match="fits the declared sources fjord and sound"):
        declared_source(dump, {"fjord": one, "sound": other})


def test_ship_type_texts_missing_from_the_map_are_counted_named_and_stored(tmp_path):
    import json

    from tasks.config import SourceMapping

    rows = ["boat,time,y,x,kind"]
    kinds = ["Cargo"] * 5 + ["Fishing"] * 3 + ["Pleasure"] * 2 + [""]
    rows += [f"{i},2020-12-08 10:{i:02d}:00,40.6,-74.0,{k}" for i, k in enumerate(kinds)]
    dump = tmp_path / "kinds.csv"
    dump.write_text("\n".join(rows) + "\n")
    columns = {"mmsi": "boat", "ts": "time", "lat": "y", "lon": "x", "ship_type": "kind"}
    mapping = SourceMapping(columns=columns, ship_type_map={"Cargo": 70}, mmsi_is_real=False)
    result = ingest_file(dump, tmp_path / "data", CONFIG, {"fjord": mapping})
    assert result.source == "fjord" and result.rows_written == len(kinds)
    assert "5 rows have ship-type texts not in [sources.fjord] ship_type_map" in result.warning
    assert "'Fishing' (3), 'Pleasure' (2)" in result.warning
    con = warehouse.connect(tmp_path / "data", read_only=True)
    try:
        stored = con.execute("select unmapped_ship_types from ingest_manifest").fetchone()[0]
    finally:
        con.close()
    assert json.loads(stored) == {"Fishing": 3, "Pleasure": 2}


@pytest.mark.parametrize(
    ("column", "value", "reason"),
    [
        ("lat", "inf", "bad_lat"),
        ("lon", "-inf", "bad_lon"),
        ("time", "0001-01-01 00:00:00", "bad_ts"),
        ("time", "9999-12-31 23:59:59", "bad_ts"),
        ("speed", "inf", "bad_sog"),
    ],
)
def test_implausible_values_are_unparseable(tmp_path, column, value, reason):
    from tasks.config import SourceMapping

    header = ["boat", "time", "y", "x", "speed"]
    good = [
        ["1", f"2020-12-08 {10 + i // 60}:{i % 60:02d}:00", "40.6", "-74.0", "5.0"]
        for i in range(300)
    ]
    bad = dict(zip(header, good[0], strict=True)) | {
        {"lat": "y", "lon": "x"}.get(column, column): value
    }
    dump = tmp_path / "values.csv"
    dump.write_text("\n".join(",".join(r) for r in [header, *good, list(bad.values())]) + "\n")
    columns = {"mmsi": "boat", "ts": "time", "lat": "y", "lon": "x", "sog": "speed"}
    mapping = SourceMapping(columns=columns, mmsi_is_real=False)
    result = ingest_file(dump, tmp_path / "data", CONFIG, {"fjord": mapping})
    assert result.rows_written == 300
    con = warehouse.connect(tmp_path / "data", read_only=True)
    try:
        unparseable = con.execute("select unparseable from ingest_manifest").fetchone()[0]
    finally:
        con.close()
    assert reason in unparseable


def test_a_second_writer_is_told_another_process_is_writing(noaa_hour, tmp_path, monkeypatch):
    import subprocess
    import sys

    data = tmp_path / "data"
    ingest(noaa_hour, data)
    before = snapshot(data)
    holder = subprocess.Popen(
        [
            sys.executable,
            "-c",
            "import duckdb, sys, time; con = duckdb.connect(sys.argv[1]); print('ready', "
            "flush=True); time.sleep(60)",
            str(data / warehouse.WAREHOUSE_FILE),
        ],
        stdout=subprocess.PIPE,
        text=True,
    )
    try:
        assert holder.stdout.readline().strip() == "ready"
        monkeypatch.setenv("VESSEL_PINN_LOCK_WAIT_S", "1")
        with pytest.raises(warehouse.StageError, match="another vessel-pinn process is writing"):
            ingest(noaa_hour, data)
    finally:
        holder.kill()
        holder.wait()
    assert snapshot(data) == before


FULL_DISK_CHILD = """
import resource, signal, sys
from pathlib import Path
from tasks.config import IngestConfig
from tasks.ingest.files import IngestError, ingest_file
signal.signal(signal.SIGXFSZ, signal.SIG_IGN)  # a write past the limit fails with EFBIG
resource.setrlimit(resource.RLIMIT_FSIZE, (150_000, 150_000))
try:
    ingest_file(Path(sys.argv[2]), Path(sys.argv[1]), IngestConfig(), {})
except IngestError as exc:
    print(exc)
"""


def test_a_full_disk_is_one_error_naming_the_data_dir_and_stores_nothing(
    noaa_hour, ny_week, tmp_path
):
    ingest(noaa_hour, tmp_path)
    before = snapshot(tmp_path)
    child = [sys.executable, "-c", FULL_DISK_CHILD, str(tmp_path), str(ny_week)]
    done = subprocess.run(child, capture_output=True, text=True, timeout=300)
    assert done.stdout.startswith(f"{tmp_path}: no space left while ingesting {ny_week.name}")
    assert snapshot(tmp_path) == before
    assert not [p for p in tmp_path.glob("archive/**/*") if p.name.endswith(".tmp")]
    assert ingest(ny_week, tmp_path).status == "ingested"  # space back: it goes in whole


def test_a_parquet_column_of_the_wrong_type_is_named_with_its_type(tmp_path):
    import pyarrow as pa
    import pyarrow.parquet as pq

    from tasks.ingest.files import IngestError
    from tests.hostile import canonical

    path = tmp_path / "typed.parquet"
    pq.write_table(canonical(ts=pa.array([0] * 200, pa.time64("us"))), path)
    with pytest.raises(IngestError, match=r"column 'ts' \(ts\) is of type time64\[us\]"):
        ingest(path, tmp_path / "data")
    pq.write_table(canonical(lat=pa.array([True] * 200)), path)
    with pytest.raises(IngestError, match=r"column 'lat' \(lat\) is of type bool; expected a num"):
        ingest(path, tmp_path / "data")


def test_a_fractional_mmsi_is_unparseable_never_truncated(tmp_path):
    import pyarrow as pa
    import pyarrow.parquet as pq

    from tests.hostile import canonical

    mmsi = [367000140.0] * 199 + [212911000.7]
    path = tmp_path / "floats.parquet"
    pq.write_table(canonical(mmsi=pa.array(mmsi)), path)
    result = ingest(path, tmp_path / "data")
    assert result.rows_written == 199
    with warehouse.connect(tmp_path / "data", read_only=True) as con:
        stored = con.execute("select distinct mmsi from stg_positions").fetchall()
        unparseable = con.execute("select unparseable from ingest_manifest").fetchone()[0]
    assert stored == [(367000140,)] and '"bad_mmsi": 1' in unparseable


def test_a_parquet_file_whose_page_checksum_fails_is_refused(tmp_path):
    from tasks.ingest.files import IngestError
    from tests.hostile import corrupted_in_the_middle

    path = tmp_path / "corrupt.parquet"
    path.write_bytes(corrupted_in_the_middle())
    with pytest.raises(IngestError, match=r"corrupt\.parquet: not a readable Parquet file.*CRC"):
        ingest(path, tmp_path / "data")
