"""Commands never destroy data: sql only reads, outputs never replace what they did not write,
and a missing, damaged, read-only or oddly named data dir is one line that changes nothing."""

import hashlib
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from flows.cli import app
from tasks import warehouse
from tests.hostile import NOAA

BINARY = os.fsdecode(Path(sys.executable).parent / "vessel-pinn")


def cli(*args: str) -> tuple[int, str, str]:
    from typer.testing import CliRunner

    result = CliRunner().invoke(app, [str(a) for a in args])
    return result.exit_code, result.stdout, result.stderr


def digest(folder: Path) -> str:
    """Every file under `folder`, path and bytes: what no refused command may change."""
    h = hashlib.sha256()
    for path in sorted(p for p in folder.rglob("*") if p.is_file() and "logs" not in p.parts):
        h.update(path.relative_to(folder).as_posix().encode() + path.read_bytes())
    return h.hexdigest()


def one_error_line(code: int, stderr: str, *needles: str) -> None:
    lines = stderr.strip().splitlines()
    assert code == 1 and len(lines) == 1 and lines[0].startswith("error: "), stderr
    assert "unexpected" not in stderr, stderr
    for needle in needles:
        assert needle in lines[0], (needle, stderr)


@pytest.fixture(scope="module")
def data(tmp_path_factory) -> Path:
    folder = tmp_path_factory.mktemp("destructive") / "data"
    assert cli("ingest", NOAA, "--data-dir", folder, "--quiet")[0] == 0
    return folder


def writing_statements(data: Path, elsewhere: Path) -> list[str]:
    archived = next((data / "archive").rglob("*.parquet"))
    return [
        f"copy (select 42 as x) to '{archived}'",
        "copy (select 42 as x) to 'archive/month=2020-06/x.parquet'",
        f"export database '{elsewhere / 'export'}'",
        f"attach '{elsewhere / 'other.duckdb'}' as other",
        "install httpfs",
        "load parquet",
        "set threads = 1",
        "pragma threads = 1",
        "create view t as select 1",
        "drop view stg_positions",
        "delete from ingest_manifest",
        f"select 1; copy (select 1) to '{elsewhere / 'y.csv'}'",
        f"explain analyze copy (select 1) to '{elsewhere / 'z.csv'}'",
        "call pragma_version()",
    ]


def test_sql_refuses_every_statement_that_writes_or_loads(data, tmp_path):
    before = digest(data)
    for statement in writing_statements(data, tmp_path):
        code, _, stderr = cli("sql", statement, "--data-dir", data)
        one_error_line(code, stderr, "refused", "is read-only")
    assert digest(data) == before and not list(tmp_path.iterdir())
    code, stdout, _ = cli("sql", "select count(*) as n from stg_positions", "--data-dir", data)
    assert code == 0 and "8689" in stdout.replace(",", "")


def test_predict_never_replaces_what_it_did_not_write(data, tmp_path):
    foreign = tmp_path / "notes.parquet"
    foreign.write_bytes(b"someone else's file")
    os.mkfifo(tmp_path / "fifo.parquet")
    (tmp_path / "folder.parquet").mkdir()
    (tmp_path / "link.parquet").symlink_to(foreign)
    cases = {
        data / warehouse.WAREHOUSE_FILE: "inside the data dir",
        next((data / "archive").rglob("*.parquet")): "inside the data dir",
        foreign: "was not written by this command",
        tmp_path / "fifo.parquet": "not a regular file",
        tmp_path / "folder.parquet": "is a folder",
        tmp_path / "link.parquet": "is a symbolic link",
    }
    before = digest(data), foreign.read_bytes()
    for out, message in cases.items():
        code, _, stderr = cli(
            "predict", "--run", "best", "--input", NOAA, "--out", out, "--data-dir", data
        )
        one_error_line(code, stderr, str(out), message)
    assert (digest(data), foreign.read_bytes()) == before
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(
        ["notes.parquet", "fifo.parquet", "folder.parquet", "link.parquet"]
    )  # nothing staged beside them was left behind


@pytest.mark.parametrize("age", ["-1", "nan", "inf", "0"])
def test_predict_refuses_a_max_age_that_is_not_a_positive_number(data, tmp_path, age):
    code, _, stderr = cli(
        "predict", "--run", "best", "--input", NOAA, "--out", tmp_path / "p.parquet",
        "--data-dir", data, "--max-age-min", age,
    )  # fmt: skip
    one_error_line(code, stderr, "--max-age-min")


def test_predict_with_no_trained_run_says_so(data, tmp_path):
    out = tmp_path / "p.parquet"
    code, _, stderr = cli(
        "predict", "--run", "best", "--input", NOAA, "--out", out, "--data-dir", data
    )
    one_error_line(code, stderr, "no completed runs", "vessel-pinn train")
    assert not out.exists()


def test_a_report_build_dir_inside_the_data_dir_is_refused(data):
    before = digest(data)
    code, _, stderr = cli("report", "--data-dir", data, "--build-dir", data / "reports")
    one_error_line(code, stderr, "inside the data dir")
    assert digest(data) == before and not (data / "reports").exists()


@pytest.mark.parametrize("command", ["prepare", "train", "report", "status"])
def test_a_missing_or_empty_data_dir_is_refused_and_nothing_is_created(tmp_path, command):
    missing, empty = tmp_path / "missing" / "data", tmp_path / "empty"
    empty.mkdir()
    for folder in (missing, empty):
        code, _, stderr = cli(command, "--data-dir", folder)
        one_error_line(code, stderr, str(folder))
    assert not missing.parent.exists() and not list(empty.iterdir())


@pytest.mark.parametrize("size", [0, 20_000])
def test_a_truncated_warehouse_is_one_line_and_kept(data, tmp_path, size):
    broken = tmp_path / "data"
    shutil.copytree(data, broken)
    wh = broken / warehouse.WAREHOUSE_FILE
    wh.write_bytes(wh.read_bytes()[:size])
    before = digest(broken)
    for command in ("status", "prepare"):
        code, _, stderr = cli(command, "--data-dir", broken)
        one_error_line(code, stderr, "not a readable DuckDB warehouse", "damaged or truncated")
    assert digest(broken) == before


def test_a_data_dir_with_glob_characters_is_used_literally(tmp_path):
    from tasks.samples import bundled_sample_path
    from tests.conftest import CONFIGS

    data = tmp_path / "run [1] *% it's" / "data"
    sibling = tmp_path / "run 1 x% it's" / "data"  # what `[1]` and `*` would match as globs
    demo = CONFIGS / "demo.toml"
    for folder in (data, sibling):
        assert cli("ingest", bundled_sample_path(), "--data-dir", folder, "--quiet")[0] == 0
    code, stdout, stderr = cli("prepare", "--data-dir", data, "--config", demo, "--quiet")
    assert code == 0 and "prepared" in stdout, stderr
    _, stdout, _ = cli("sql", "select count(*) from fct_windows", "--data-dir", data)
    assert int(stdout.split("│")[-2].replace(",", "")) > 1_000
    assert not (sibling / "prepared").exists()


@pytest.mark.parametrize("name", ["what?", "back\\slash"])
def test_a_data_dir_duckdb_cannot_open_is_named_in_one_line(tmp_path, name):
    folder = tmp_path / name / "data"
    code, _, stderr = cli("ingest", NOAA, "--data-dir", folder)
    one_error_line(code, stderr, str(folder), "choose a data dir path without them")
    assert not folder.exists()


def test_a_data_dir_path_too_long_is_one_line(tmp_path):
    folder = tmp_path / ("x" * 250) / ("y" * 250) / ("z" * 4500)
    code, _, stderr = cli("ingest", NOAA, "--data-dir", folder)
    one_error_line(code, stderr, "too long")


def run_binary(args: list[str], prefix: list[str] | None = None) -> tuple[int, str]:
    """Exit code and stderr of the real `vessel-pinn`, behind a command `prefix`."""
    command = [*(prefix or []), BINARY, *args]
    done = subprocess.run(command, capture_output=True, text=True, timeout=300)
    return done.returncode, done.stderr


def without_permission_override() -> list[str]:
    """A prefix under which even root obeys file modes (no CAP_DAC_OVERRIDE)."""
    if os.geteuid() != 0:
        return []
    if shutil.which("setpriv") is None:
        pytest.skip("root without setpriv: permission bits cannot be enforced here")
    return ["setpriv", "--bounding-set=-dac_override,-dac_read_search"]


def test_a_data_dir_without_permission_is_one_line(tmp_path):
    locked = tmp_path / "locked"
    locked.mkdir()
    os.chmod(locked, 0o000)
    try:
        for args in (["status"], ["ingest", str(NOAA)]):
            code, stderr = run_binary(
                [*args, "--data-dir", str(locked / "data")], without_permission_override()
            )
            one_error_line(code, stderr, str(locked), "ermission denied")
    finally:
        os.chmod(locked, 0o755)


def read_only_mount(source: Path, target: Path) -> list[str]:
    """A command prefix that runs under a private mount namespace with `target` a read-only
    view of `source`; skips where this machine lends no mount namespace."""
    script = f"mount --bind '{source}' '{target}' && mount -o remount,bind,ro '{target}' && "
    probe = subprocess.run(
        ["unshare", "-rm", "sh", "-c", script + "true"], capture_output=True, timeout=30
    )
    if probe.returncode != 0:
        pytest.skip(f"no mount namespace here: {probe.stderr.decode().strip()[:200]}")
    return ["unshare", "-rm", "sh", "-c", script + 'exec "$@"', "sh"]


def test_a_read_only_data_dir_is_one_line_and_unchanged(data, tmp_path):
    source, view = tmp_path / "source", tmp_path / "view"
    shutil.copytree(data, source / "data")
    view.mkdir()
    prefix = read_only_mount(source, view)
    before = digest(source)
    for args in (["ingest", str(NOAA)], ["prepare"], ["report"]):
        code, stderr = run_binary([*args, "--data-dir", str(view / "data")], prefix)
        one_error_line(code, stderr, str(view / "data"), "read-only file system")
    code, _ = run_binary(["sql", "select 1", "--data-dir", str(view / "data")], prefix)
    assert code == 0  # reading a read-only data dir works
    assert digest(source) == before
