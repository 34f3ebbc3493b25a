"""Ingest on real dumps: counts, provenance, idempotence, refusals that leave the archive alone."""

import shutil
from pathlib import Path

import duckdb
import polars as pl
import pytest

from tasks import warehouse
from tasks.ingest import archive
from tasks.ingest.files import IngestError, ingest_file
from tasks.train.grid import expand_grid
from tests.tasks.ingest.ingesting import CONFIG, ingest, snapshot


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
    from tasks.cleaning import sql_stages
    from tasks.config import CleanConfig, SourceMapping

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
    from tasks.inspect.status import describe_status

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
        text = describe_status(con, data, load_config(None), tmp_path / "build", expand_grid)
    finally:
        con.close()
    months = [line for line in text.splitlines() if "file(s)" in line]
    counts = [int(line.split(", ")[1].split()[0].replace(",", "")) for line in months]
    assert len(months) == 3 and len(set(counts)) == 3
    assert all(line.endswith("positions, not prepared") for line in months)
    assert sum(counts) == result.rows_written == frame.height
