"""Ingest on real dumps: counts, provenance, idempotence, refusals that leave the archive alone."""

import shutil
import subprocess
import sys
from pathlib import Path

import duckdb
import polars as pl
import pytest

from tasks import warehouse
from tasks.config import IngestConfig
from tasks.ingest import archive
from tasks.ingest.files import IngestError, ingest_file

CONFIG = IngestConfig()


def ingest(path: Path, data_dir: Path, **kwargs):
    return ingest_file(path, data_dir, CONFIG, {}, **kwargs)


def snapshot(data_dir: Path) -> tuple:
    files = sorted(
        (p.relative_to(data_dir), p.read_bytes())
        for p in data_dir.glob("archive/**/*")
        if p.is_file()
    )
    con = warehouse.connect(data_dir, read_only=True)
    try:
        manifest = con.execute(
            "select sha256, input_path, rows_written from ingest_manifest order by 1"
        ).fetchall()
        staged = con.execute("select count(*) from stg_positions").fetchall()
    finally:
        con.close()
    return files, manifest, staged


def test_dma_zip_lands_whole_in_its_month(dma_zip, tmp_path):
    result = ingest(dma_zip, tmp_path)
    assert (result.status, result.source, result.rows_read, result.rows_written) == (
        "ingested",
        "dma",
        102_667,
        102_667,
    )
    assert result.months == ("2022-11",)
    parts = list((tmp_path / "archive" / "month=2022-11").glob("*.parquet"))
    assert len(parts) == 1
    assert pq_codec(parts[0]) == "ZSTD"
    con = duckdb.connect(str(tmp_path / "warehouse.duckdb"), read_only=True)  # as by hand:
    con.execute("set file_search_path = $p", {"p": str(tmp_path)})  # views name data-dir paths
    sources = con.execute(
        "select source, count(*), count(distinct source_file) from stg_positions group by 1"
    ).fetchall()
    assert sources == [("dma", 102_667, 1)]
    # ingest keeps what cleaning removes later: base stations and duplicates are still there
    assert (
        con.execute("select count(*) from stg_positions where mmsi = 2190066").fetchall()[0][0]
        == 1080
    )


def pq_codec(path: Path) -> str:
    import pyarrow.parquet as pq

    return pq.ParquetFile(path).metadata.row_group(0).column(0).compression


def test_raw_marinecadastre_hour(noaa_hour, tmp_path):
    result = ingest(noaa_hour, tmp_path)
    assert (result.source, result.rows_written, result.months) == ("noaa", 8_689, ("2020-06",))
    con = warehouse.connect(tmp_path, read_only=True)
    negative = con.execute("select count(*) from stg_positions where cog_deg < 0").fetchall()[0][0]
    assert negative == 4_463  # kept as reported; cleaning wraps them


def test_positions_only_week_gets_derived_kinematics(ny_week, tmp_path):
    result = ingest(ny_week, tmp_path)
    assert (result.source, result.rows_written) == ("tracktable", 172_679)
    con = warehouse.connect(tmp_path, read_only=True)
    flagged, with_sog, vessels = con.execute(
        "select bool_and(kinematics_derived), count(sog_kn), count(distinct mmsi) "
        "from stg_positions"
    ).fetchall()[0]
    assert flagged and vessels == 140
    assert with_sog > 0.95 * 172_679


def test_same_bytes_twice_or_renamed_change_nothing(dma_zip, tmp_path):
    data = tmp_path / "data"
    ingest(dma_zip, data)
    before = snapshot(data)
    assert ingest(dma_zip, data).status == "skipped"
    renamed = tmp_path / "copy-under-another-name.zip"
    shutil.copy(dma_zip, renamed)
    assert ingest(renamed, data).status == "skipped"
    assert snapshot(data) == before


def test_reissued_file_is_refused_then_replaced_in_one_step(noaa_hour, tmp_path):
    data, dump = tmp_path / "data", tmp_path / "AIS_2020_06_30.csv"
    shutil.copy(noaa_hour, dump)
    ingest(dump, data)
    before = snapshot(data)
    lines = dump.read_text().splitlines(keepends=True)
    dump.write_text("".join(lines[:-100]))
    with pytest.raises(IngestError, match="--replace"):
        ingest(dump, data)
    assert snapshot(data) == before
    assert ingest(dump, data, replace=True).status == "replaced"
    files, manifest, staged = snapshot(data)
    assert len(files) == 1 and len(manifest) == 1 and staged == [(8_689 - 100,)]


def test_truncated_zip_exits_with_the_file_named_and_nothing_written(dma_zip, tmp_path):
    data = tmp_path / "data"
    ingest(dma_zip, data)
    before = snapshot(data)
    truncated = tmp_path / "aisdk-truncated.zip"
    truncated.write_bytes(dma_zip.read_bytes()[: dma_zip.stat().st_size // 2])
    with pytest.raises(IngestError, match="aisdk-truncated.zip"):
        ingest(truncated, data)
    assert snapshot(data) == before
    assert not list(data.glob("archive/**/*.tmp"))


def test_corrupt_parquet_is_refused(dma_zip, tmp_path):
    data = tmp_path / "data"
    ingest(dma_zip, data)
    before = snapshot(data)
    corrupt = tmp_path / "positions.parquet"
    corrupt.write_bytes(b"PAR1" + b"\x00garbage" * 100)
    with pytest.raises(IngestError, match=r"positions\.parquet.*Parquet"):
        ingest(corrupt, data)
    assert snapshot(data) == before


def test_unparseable_timestamps_name_file_column_and_line(noaa_hour, tmp_path):
    bad = tmp_path / "AIS_bad_times.csv"
    lines = noaa_hour.read_text().splitlines(keepends=True)
    bad.write_text(
        lines[0] + "".join(line.replace("2020-06-30T", "30/06/2020 ") for line in lines[1:])
    )
    with pytest.raises(IngestError, match=r"AIS_bad_times\.csv.*'BaseDateTime'.*line 2"):
        ingest(bad, tmp_path / "data")
    assert not (tmp_path / "data" / "archive").exists() or not list(
        (tmp_path / "data" / "archive").rglob("*.parquet")
    )


def test_canonical_parquet_round_trip(dma_zip, tmp_path):
    ingest(dma_zip, tmp_path / "one")
    exported = tmp_path / "export.parquet"
    part = next((tmp_path / "one" / "archive").rglob("*.parquet"))
    pl.read_parquet(part).write_parquet(exported)
    result = ingest(exported, tmp_path / "two")
    assert (result.source, result.rows_written) == ("parquet", 102_667)


def test_crash_leftovers_are_swept_and_never_visible(dma_zip, tmp_path):
    data = tmp_path / "data"
    ingest(dma_zip, data)
    orphan = data / "archive" / "month=2022-11" / "0123456789abcdef0123.parquet.tmp"
    foreign = data / "archive" / "month=2022-11" / "notes.parquet"  # not a name we write
    shutil.copy(next((data / "archive").rglob("*.parquet")), orphan)
    shutil.copy(orphan, foreign)
    assert snapshot(data)[2] == [(102_667,)]  # the view lists committed files only
    left_scratch = data / "tmp" / f"{archive.SCRATCH_PREFIX}x1y2" / "parsed.parquet"
    left_scratch.parent.mkdir(parents=True)
    left_scratch.write_bytes(b"left by an ingest killed mid-way")
    duckdb_spill = data / "tmp" / "duckdb_temp_storage-0.tmp"  # not ours: kept
    duckdb_spill.write_bytes(b"")
    con = warehouse.connect(data)
    assert archive.remove_orphans(con, data) == [orphan]
    con.close()
    assert foreign.exists() and duckdb_spill.exists()
    assert not left_scratch.parent.exists()


def test_a_copied_data_dir_keeps_its_files_and_works_without_the_original(
    dma_zip, noaa_hour, tmp_path
):
    original, copy = tmp_path / "original", tmp_path / "copy"
    ingest(dma_zip, original)
    shutil.copytree(original, copy, symlinks=True)
    ingest(noaa_hour, copy)  # its orphan sweep must not take the copied files for orphans
    shutil.move(original, tmp_path / "moved")
    moved = tmp_path / "moved"
    for data, rows in ((moved, 102_667), (copy, 102_667 + 8_689)):
        con = warehouse.connect(data, read_only=True)
        try:
            assert con.execute("select count(*) from stg_positions").fetchall() == [(rows,)]
            paths = con.execute("select unnest(files) from ingest_manifest").fetchall()
        finally:
            con.close()
        assert all(not p.startswith("/") and (data / p).exists() for (p,) in paths)


def test_quotes_and_semicolons_in_paths_and_values_are_data(noaa_hour, tmp_path):
    from tasks.config import CleanConfig, SourceMapping
    from tasks.prepare import sql_stages

    data = tmp_path / "it's; drop table ingest_manifest; --"
    dump = tmp_path / "O'Brien; select 1.csv"
    rows = [line.split(",") for line in noaa_hour.read_text().splitlines()[1:]]
    text = "".join(f"{r[3]},{r[0]},{r[2]},{r[1]},Quote'd; type\n" for r in rows)
    dump.write_text("id,t,y,x,kind\n" + text)
    mapping = SourceMapping(
        columns={"mmsi": "id", "ts": "t", "lat": "y", "lon": "x", "ship_type": "kind"},
        ship_type_map={"Quote'd; type": 70},
    )
    result = ingest_file(dump, data, CONFIG, {"odd": mapping}, source="odd")
    assert result.rows_written == 8_689
    con = warehouse.connect(data)
    try:
        counts = sql_stages.build_clean(
            con, sql_stages.clean_params(CleanConfig(ship_types=["cargo"]), {"odd": mapping})
        )
        assert counts.rows_in == 8_689
        assert con.execute("select count(*) from ingest_manifest").fetchall() == [(1,)]
        assert con.execute("select distinct ship_type from stg_positions").fetchall() == [(70,)]
        assert con.execute("select any_value(source_file) from stg_positions").fetchall() == [
            (dump.name,)
        ]
    finally:
        con.close()


def test_many_files_of_one_month_all_land_in_its_partition(noaa_hour, tmp_path):
    lines = noaa_hour.read_text().splitlines(keepends=True)
    halves = [tmp_path / "AIS_2020_06_30_a.csv", tmp_path / "AIS_2020_06_30_b.csv"]
    halves[0].write_text("".join(lines[: len(lines) // 2]))
    halves[1].write_text(lines[0] + "".join(lines[len(lines) // 2 :]))
    data = tmp_path / "data"
    assert [ingest(h, data).status for h in halves] == ["ingested", "ingested"]
    assert len(list((data / "archive" / "month=2020-06").glob("*.parquet"))) == 2
    assert snapshot(data)[2] == [(8_689,)]


def test_status_counts_positions_per_month_for_a_file_spanning_three_months(dma_zip, tmp_path):
    from tasks.config import load_config
    from tasks.report.status import describe_status

    ingest(dma_zip, tmp_path / "one")
    frame = pl.read_parquet(next((tmp_path / "one" / "archive").rglob("*.parquet")))
    shift = (
        pl.when(pl.int_range(pl.len()) < 50_000)
        .then(pl.duration(days=0))
        .when(pl.int_range(pl.len()) < 80_000)
        .then(pl.duration(days=31))
        .otherwise(pl.duration(days=62))
    )
    spanning = tmp_path / "three_months.parquet"
    frame.drop("month", strict=False).with_columns(pl.col("ts") + shift).write_parquet(spanning)
    data = tmp_path / "data"
    result = ingest(spanning, data)
    con = warehouse.connect(data, read_only=True)
    try:
        text = describe_status(con, data, load_config(None), tmp_path / "build")
    finally:
        con.close()
    months = [line for line in text.splitlines() if "file(s)" in line]
    counts = [int(line.split(", ")[1].split()[0].replace(",", "")) for line in months]
    assert len(months) == 3 and len(set(counts)) == 3
    assert sum(counts) == result.rows_written == frame.height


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
