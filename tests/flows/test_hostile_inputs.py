"""Hostile inputs: each is refused with one `error:` line naming it, and changes nothing stored."""

import gzip
import io
import os
import subprocess
import sys
import zipfile
from pathlib import Path

import polars as pl
import pyarrow as pa
import pyarrow.parquet as pq
import pytest

from flows.cli import app
from tasks import warehouse
from tasks.samples import sample_dir
from tests.hostile import canonical, corrupted_in_the_middle

NOAA = sample_dir() / "NYHarbor_2020_06_30_first_hour.csv"
HEADER = NOAA.read_text().splitlines()[0]
ROW = NOAA.read_text().splitlines()[1]
BINARY = os.fsdecode(Path(sys.executable).parent / "vessel-pinn")


def rows_with(column: str, value: str, n: int = 50) -> str:
    """NOAA rows whose `column` is `value` in every row."""
    names = HEADER.split(",")
    fields = ROW.split(",")
    fields[names.index(column)] = value
    return HEADER + "\n" + "\n".join([",".join(fields)] * n) + "\n"


def zipped(members: dict[str, bytes], **kwargs) -> bytes:
    buffer = io.BytesIO()
    with zipfile.ZipFile(buffer, "w", **kwargs) as archive:
        for name, data in members.items():
            archive.writestr(name, data)
    return buffer.getvalue()


def encrypted_flag(data: bytes) -> bytes:
    """A zip whose entry says it is encrypted (the flag bit in both headers)."""
    raw = bytearray(data)
    raw[raw.find(b"PK\x03\x04") + 6] |= 1
    raw[raw.find(b"PK\x01\x02") + 8] |= 1
    return bytes(raw)


def parquet_bytes(table: pa.Table) -> bytes:
    sink = io.BytesIO()
    pq.write_table(table, sink)
    return sink.getvalue()


GOOD_ZIP = zipped({"AIS.csv": NOAA.read_bytes()}, compression=zipfile.ZIP_DEFLATED)
HOSTILE: dict[str, bytes] = {
    "truncated_10.zip": GOOD_ZIP[: len(GOOD_ZIP) // 10],
    "truncated_50.zip": GOOD_ZIP[: len(GOOD_ZIP) // 2],
    "truncated_99.zip": GOOD_ZIP[:-30],
    "no_csv_inside.zip": zipped({"readme.md": b"hello"}),
    "two_csvs.zip": zipped({"a.csv": NOAA.read_bytes(), "b.csv": NOAA.read_bytes()}),
    "empty.zip": zipped({}),
    "encrypted.zip": encrypted_flag(zipped({"AIS.csv": NOAA.read_bytes()})),
    "zip_named.traj": GOOD_ZIP,
    "zip_named.parquet": GOOD_ZIP,
    "gzip_named.csv": gzip.compress(NOAA.read_bytes()),
    "gzip_named.zip": gzip.compress(NOAA.read_bytes()),
    "random.zip": os.urandom(4096),
    "random.csv": b"\x00\x8c" + os.urandom(4096),
    "random.traj": b"\x8c" + os.urandom(4096),
    "random.parquet": os.urandom(4096),
    "truncated.parquet": parquet_bytes(pa.table({"mmsi": [1]}))[:-12],
    "parquet_named.csv": parquet_bytes(pa.table({"mmsi": [1]})),
    "struct_column.parquet": parquet_bytes(pa.table({"mmsi": [1], "s": [{"a": 1}]})),
    "empty.csv": b"",
    "empty.traj": b"",
    "empty.parquet": b"",
    "header_only.csv": (HEADER + "\n").encode(),
    "nul_bytes.csv": b"\x00" * 5000,
    "unknown_header.csv": b"a,b,c\n1,2,3\n",
    "semicolons.csv": (HEADER.replace(",", ";") + "\n" + ROW.replace(",", ";") + "\n").encode(),
    "utf16.csv": (HEADER + "\n" + ROW + "\n").encode("utf-16"),
    "bad_timestamps.csv": rows_with("BaseDateTime", "yesterday").encode(),
    "year_0001.csv": rows_with("BaseDateTime", "0001-01-01T00:00:00").encode(),
    "year_9999.csv": rows_with("BaseDateTime", "9999-12-31T23:59:59").encode(),
    "inf_latitude.csv": rows_with("LAT", "inf").encode(),
    "nan_longitude.csv": rows_with("LON", "nan").encode(),
    "inf_speed.csv": rows_with("SOG", "inf").encode(),
    "text_mmsi.csv": rows_with("MMSI", "not-a-number").encode(),
    "latin1_mmsi.csv": rows_with("MMSI", "36\xd8").encode("latin-1"),
    "unbalanced_quote.csv": (HEADER + '\n"' + ROW + "\n").encode() * 3,
    "missing_lat_column.csv": rows_with("LAT", "1").replace(",LAT,", ",LATX,").encode(),
    "only_newlines.csv": (HEADER + "\n").encode() + b"\n" * 200_000,
    "bomb.zip": zipped({"AIS.csv": b"\n" * 30_000_000}, compression=zipfile.ZIP_DEFLATED),
    "bad_traj_record.traj": b"*T*,x,y\n",
    "time64_ts.parquet": parquet_bytes(canonical(ts=pa.array([0] * 200, pa.time64("us")))),
    "struct_mmsi.parquet": parquet_bytes(canonical(mmsi=pa.array([{"a": 1}] * 200))),
    "boolean_lat.parquet": parquet_bytes(canonical(lat=pa.array([True] * 200))),
    "list_lon.parquet": parquet_bytes(canonical(lon=pa.array([[1.0]] * 200))),
    "binary_sog.parquet": parquet_bytes(canonical(sog_kn=pa.array([b"5"] * 200))),
    "map_cog.parquet": parquet_bytes(
        canonical(cog_deg=pa.array([[("a", 1)]] * 200, pa.map_(pa.string(), pa.int64())))
    ),
    "fractional_mmsi.parquet": parquet_bytes(canonical(mmsi=pa.array([212911000.7] * 200))),
    "corrupted_in_the_middle.parquet": corrupted_in_the_middle(),
}
PATHS = ["missing.csv", "a_folder.csv", "loop.csv", "x" * 250 + ".csv", "dangling.csv"]


def fingerprint(data: Path) -> tuple:
    """What must not change: the archive's files and the manifest's and view's contents."""
    files = sorted(
        (p.relative_to(data).as_posix(), p.stat().st_size) for p in (data / "archive").rglob("*")
    )
    con = warehouse.connect(data, read_only=True)
    try:
        manifest = con.execute("select sha256, rows_written from ingest_manifest").fetchall()
        rows = con.execute("select count(*) from stg_positions").fetchall()
    finally:
        con.close()
    return files, sorted(manifest), rows


@pytest.fixture(scope="module")
def data(tmp_path_factory):
    root = tmp_path_factory.mktemp("hostile")
    data = root / "data"
    run_cli(["ingest", str(NOAA), "--data-dir", str(data)], in_process=True)
    inputs = root / "inputs"
    inputs.mkdir()
    for name, content in HOSTILE.items():
        (inputs / name).write_bytes(content)
    (inputs / "a_folder.csv").mkdir()
    (inputs / "loop.csv").symlink_to(inputs / "loop2.csv")
    (inputs / "loop2.csv").symlink_to(inputs / "loop.csv")
    (inputs / "dangling.csv").symlink_to(inputs / "nowhere.csv")
    return data, inputs


def run_cli(args: list[str], in_process: bool) -> tuple[int, str]:
    """Exit code and stderr of `vessel-pinn ARGS`: the real binary, or its entry in-process."""
    if not in_process:
        done = subprocess.run([BINARY, *args], capture_output=True, text=True, timeout=300)
        return done.returncode, done.stderr
    from typer.testing import CliRunner

    result = CliRunner().invoke(app, args)
    return result.exit_code, result.stderr


def assert_refused(data: Path, path: Path, in_process: bool) -> None:
    before = fingerprint(data)
    code, stderr = run_cli(["ingest", str(path), "--data-dir", str(data), "--quiet"], in_process)
    lines = stderr.strip().splitlines()
    assert code == 1, (path.name, stderr)
    assert len(lines) == 1 and lines[0].startswith("error: "), (path.name, stderr)
    assert path.name[:40] in lines[0], (path.name, stderr)  # the file is named
    assert "Traceback" not in stderr and "unexpected" not in stderr
    assert fingerprint(data) == before


@pytest.mark.parametrize("name", [*HOSTILE, *PATHS])
def test_a_hostile_input_is_refused_in_one_line_and_changes_nothing(data, name):
    data_dir, inputs = data
    assert_refused(data_dir, inputs / name, in_process=True)


@pytest.mark.parametrize("name", ["truncated_50.zip", "gzip_named.csv", "random.traj", "loop.csv"])
def test_the_real_binary_refuses_in_one_line_too(data, name):
    data_dir, inputs = data
    assert_refused(data_dir, inputs / name, in_process=False)


def test_a_data_dir_that_is_a_file_is_one_line(tmp_path):
    not_a_folder = tmp_path / "data"
    not_a_folder.write_text("x")
    code, stderr = run_cli(["ingest", str(NOAA), "--data-dir", str(not_a_folder)], False)
    assert code == 1 and stderr.strip().splitlines() == [
        f"error: {not_a_folder}: the data dir is a file, not a folder"
    ]


def ingest_in_child(path: Path, data_dir: Path) -> tuple[str, int, str]:
    """Exit code, peak RSS (KiB) and stderr of `vessel-pinn ingest PATH` in a fresh process.
    The peak is the child's own (`VmHWM`): `ru_maxrss` would carry over the pytest process's,
    which Linux keeps across the fork and exec that start the child."""
    code = (
        "import sys; from flows.cli import app; "
        f"sys.argv = ['vessel-pinn', 'ingest', {str(path)!r}, '--data-dir', "
        f"{str(data_dir)!r}, '--quiet']\n"
        "try:\n    app()\nexcept SystemExit as exit:\n    code = exit.code\n"
        "hwm = [l for l in open('/proc/self/status') if l.startswith('VmHWM:')][0]\n"
        "print(code, hwm.split()[1])"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300)
    exit_code, max_rss_kb = done.stdout.split()
    return exit_code, int(max_rss_kb), done.stderr


def test_the_newline_bomb_is_refused_under_two_gigabytes(data):
    data_dir, inputs = data
    exit_code, max_rss_kb, stderr = ingest_in_child(inputs / "bomb.zip", data_dir)
    assert exit_code == "1" and "expands" in stderr
    assert max_rss_kb < 2 * 1024 * 1024  # VmHWM is in KiB


def test_a_plain_csv_flood_of_empty_lines_is_streamed_and_refused(data, tmp_path):
    data_dir, _ = data
    flood = tmp_path / "flood.csv"
    with flood.open("wb") as fh:
        fh.write(f"{HEADER}\n{ROW}\n".encode())
        for _ in range(25):
            fh.write(b"\n" * 10_000_000)  # 250 MB of empty lines after one real row
    before = fingerprint(data_dir)
    exit_code, max_rss_kb, stderr = ingest_in_child(flood, data_dir)
    assert exit_code == "1", stderr
    assert "250,000,000 lines are empty, the first at line 3" in stderr
    assert max_rss_kb < 2 * 1024 * 1024
    assert fingerprint(data_dir) == before


def test_a_latin1_vessel_name_is_read_leniently(data, tmp_path):
    from tasks.config import IngestConfig
    from tasks.ingest.files import ingest_file

    name_column = HEADER.split(",").index("VesselName")
    fields = ROW.split(",")
    fields[name_column] = "HØVDING"
    dump = tmp_path / "names.csv"
    dump.write_bytes((HEADER + "\n" + ",".join(fields) + "\n").encode("latin-1"))
    result = ingest_file(dump, tmp_path / "data", IngestConfig(), {})
    assert result.rows_written == 1
    assert pl.read_parquet(next((tmp_path / "data" / "archive").rglob("*.parquet"))).height == 1
    con = warehouse.connect(tmp_path / "data", read_only=True)
    try:
        assert con.execute("select lossy_rows from ingest_manifest").fetchall() == [(1,)]
    finally:
        con.close()
