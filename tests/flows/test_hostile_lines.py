"""Every line of a hostile CSV is a stored row, a counted reason, or the whole file is refused."""

import pytest

from flows.cli import app
from tasks import warehouse
from tests.conftest import require_shared
from tests.hostile import CASES, REFUSED, STORED, accounting, data_lines


def ingest(path, data_dir):
    from typer.testing import CliRunner

    result = CliRunner().invoke(app, ["ingest", str(path), "--data-dir", str(data_dir), "--quiet"])
    return result.exit_code, result.stderr


def manifest_rows(data_dir) -> int:
    if not (data_dir / warehouse.WAREHOUSE_FILE).exists():
        return 0
    with warehouse.connect(data_dir, read_only=True) as con:
        return con.execute("select count(*) from ingest_manifest").fetchall()[0][0]


@pytest.mark.parametrize("name", CASES)
def test_every_line_is_stored_counted_or_the_file_refused(tmp_path, name):
    path, data = tmp_path / name, tmp_path / "data"
    path.write_bytes(CASES[name])
    code, stderr = ingest(path, data)
    if name in REFUSED:
        assert code == 1 and stderr.count("\n") == 1 and REFUSED[name] in stderr, stderr
        assert name in stderr and manifest_rows(data) == 0
        return
    assert code == 0, stderr
    account = accounting(data, CASES[name])
    assert account.balanced, account
    assert (account.stored, account.counted) == STORED[name]
    assert account.lines == data_lines(CASES[name])


def test_ragged_rows_are_dropped_never_stored_with_shifted_columns(tmp_path):
    path, data = tmp_path / "ragged.csv", tmp_path / "data"
    path.write_bytes(CASES["a_few_ragged_rows.csv"])
    assert ingest(path, data)[0] == 0
    with warehouse.connect(data, read_only=True) as con:
        lat, lon = con.execute(
            "select [min(lat), max(lat)], [min(lon), max(lon)] from stg_positions"
        ).fetchall()[0]
    assert 40 < lat[0] <= lat[1] < 41.5 and -75 < lon[0] <= lon[1] < -73  # NY Harbor, unshifted


def test_a_line_over_the_64_mb_cap_refuses_the_file(tmp_path):
    from tests.hostile import HEADER, ROWS

    path, data = tmp_path / "long_line.csv", tmp_path / "data"
    with path.open("wb") as fh:
        fh.write(f"{HEADER}\n{ROWS[0]}\n".encode())
        fh.write(ROWS[1].encode() + b"x" * (70 << 20) + b"\n")  # 70 MB in one line
        fh.write(f"{ROWS[2]}\n".encode())
    code, stderr = ingest(path, data)
    assert code == 1 and "line 3 is longer than 64 MB" in stderr, stderr
    assert manifest_rows(data) == 0


@pytest.mark.parametrize("header", ["Timestamp", "timestamp", "#Timestamp", "# TIMESTAMP"])
def test_a_dma_header_is_read_with_or_without_its_hash_in_any_case(tmp_path, header):
    import zipfile

    dma = require_shared("formats/aisdk-2022-11-01-northsea-2h.zip")
    with zipfile.ZipFile(dma) as archive:
        text = archive.read(archive.namelist()[0]).splitlines()[:501]
    path, data = tmp_path / "aisdk.csv", tmp_path / "data"
    path.write_bytes(b"\n".join([text[0].replace(b"# Timestamp", header.encode()), *text[1:]]))
    code, stderr = ingest(path, data)
    assert code == 0, stderr
    with warehouse.connect(data, read_only=True) as con:
        source, stored = con.execute("select source, rows_written from ingest_manifest").fetchall()[
            0
        ]
    assert source == "dma" and stored == 500
