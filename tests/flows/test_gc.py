"""`vessel-pinn gc`: a dry run lists exactly what nothing current refers to, `--yes` frees it, and
the current report and `predict --run best` still work after."""

import shutil

import pytest
from typer.testing import CliRunner

from tasks import warehouse
from tests.flows.smoke import SMOKE

pytestmark = pytest.mark.slow  # reads the trained smoke grid, renders a report, predicts

STALE_VERSION = "0123456789abcdef"
STALE_RUN = "lstm-basic-residual-o0-h5-stale00000"
PENDING_RUN = "lstm-basic-residual-o0-h5-pending000"  # current data and code, not yet evaluated


def _gc(data, *args: str) -> list[str]:
    from flows.cli import app

    result = CliRunner().invoke(app, ["gc", "--data-dir", str(data), *args])
    assert result.exit_code == 0, result.output
    return result.output.strip().splitlines()


def _with_stale_version_and_run(trained, tmp_path):
    """A copy of the trained data dir plus an older data version and a run of an older grid."""
    data = tmp_path / "data"
    shutil.copytree(trained[0], data)
    with warehouse.connect(data) as con:
        current = con.sql("select data_version from data_versions where is_current")
        current = current.fetchall()[0][0]
        shutil.copytree(data / "prepared" / current, data / "prepared" / STALE_VERSION)
        con.execute(
            "insert into data_versions select * replace ($v as data_version, false as is_current,"
            " replace(folder, $c, $v) as folder) from data_versions where is_current",
            {"v": STALE_VERSION, "c": current},
        )
        source = con.sql("select min(run_id) from evaluated_runs where run_id like 'lstm%'")
        source = source.fetchall()[0][0]
        for run_id, version in ((STALE_RUN, STALE_VERSION), (PENDING_RUN, current)):
            shutil.copytree(data / "runs" / source, data / "runs" / run_id)
            con.execute(
                "insert into runs select * replace ($r as run_id, $v as data_version) from runs "
                "where run_id = $s",
                {"r": run_id, "v": version, "s": source},
            )
    return data


def test_gc_lists_then_frees_exactly_the_unreferenced_and_the_current_still_works(
    trained, tmp_path
):
    data = _with_stale_version_and_run(trained, tmp_path)
    before = {p.name for p in (data / "runs").iterdir()}
    dry = _gc(data)
    assert [line.split(":")[0] for line in dry[:-1]] == [
        f"would free run {STALE_RUN}",
        f"would free data version {STALE_VERSION}",
    ]
    assert dry[-1].startswith("would free ") and "1 data version(s), 1 run(s)" in dry[-1]
    assert {p.name for p in (data / "runs").iterdir()} == before  # a dry run frees nothing
    assert (data / "prepared" / STALE_VERSION).is_dir()
    freed = _gc(data, "--yes")
    assert [line.split(":")[0] for line in freed[:-1]] == [
        f"freed run {STALE_RUN}",
        f"freed data version {STALE_VERSION}",
    ]
    assert {p.name for p in (data / "runs").iterdir()} == before - {STALE_RUN}
    assert PENDING_RUN in before  # a grid trained on the current data and code stays
    assert not (data / "prepared" / STALE_VERSION).exists()
    with warehouse.connect(data, read_only=True) as con:
        rows = con.execute("select count(*) from runs where run_id = $r", {"r": STALE_RUN})
        assert rows.fetchall() == [(0,)]
        versions = con.execute(
            "select count(*) from data_versions where data_version = $v", {"v": STALE_VERSION}
        )
        assert versions.fetchall() == [(0,)]
    assert _gc(data) == ["nothing to free: every data version and run folder is current"]
    _the_current_still_works(data, tmp_path)


def _the_current_still_works(data, tmp_path) -> None:
    """The report renders and `predict --run best` predicts on the swept data dir."""
    from flows.cli import app
    from flows.report import report_flow
    from tasks.config import load_config
    from tasks.samples import sample_dir

    report = report_flow(load_config(SMOKE), data, tmp_path / "build")
    assert (tmp_path / "build").is_dir() and str(report).endswith("index.html")
    out = tmp_path / "next.parquet"
    day = sample_dir() / "NYHarbor_2020_12_08.traj"
    args = ["--input", str(day), "--out", str(out), "--config", SMOKE, "--data-dir", str(data)]
    result = CliRunner().invoke(app, ["predict", "--run", "best", *args])
    assert result.exit_code == 0, result.output
    assert out.exists()
