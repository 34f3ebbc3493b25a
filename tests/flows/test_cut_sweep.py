"""The cut sweep's small real cuts: a report, or one `not enough data` line; a failed run
still reports, keeps its evidence, and a rerun that succeeds clears it."""

import shutil

import polars as pl
import pytest
from typer.testing import CliRunner

from flows.cli import app
from tasks import warehouse
from tests.conftest import CONFIGS, require_shared
from tests.cuts import CUTS, needs_shared, write_cut

pytestmark = pytest.mark.slow  # trains models

SWEEP = CONFIGS / "cut_sweep.toml"


def cut_named(name: str):
    cut = next(c for c in CUTS if c.name == name)
    require_shared(needs_shared(cut))
    return cut


def run_cli(path, data, reports):
    args = ["run", *([str(path)] if path else []), "--config", str(SWEEP), "--quiet"]
    return CliRunner().invoke(app, [*args, "--data-dir", str(data), "--build-dir", str(reports)])


def query(data, sql, params=None):
    with warehouse.connect(data, read_only=True) as con:
        return con.execute(sql, params or {}).fetchall()


@pytest.fixture(scope="module")
def bay(tmp_path_factory):
    """Galveston Bay's 9 vessels: one cross-fitted fold of the traffic prior has no cells."""
    root = tmp_path_factory.mktemp("bay")
    path, _ = write_cut(cut_named("gulf-galveston-bay"), root / "inputs")
    data, reports = root / "data", root / "reports"
    result = run_cli(path, data, reports)
    (version,) = query(data, "select data_version from data_versions where is_current")[0]
    folder = data / "prepared" / version
    folds = [pl.read_parquet(p) for p in sorted(folder.glob("traffic_cells_fold*.parquet"))]
    empty = sum(f.filter(pl.col("curve_points") > 0).height == 0 for f in folds)
    lanes = query(data, "select status, count(*) from runs where context = 'lanes' group by 1")
    return root, data, reports, result, empty, dict(lanes)


def test_a_prior_fold_of_no_cells_reads_as_no_prior_and_the_lanes_runs_complete(bay):
    _, _, reports, result, empty, lanes = bay
    assert result.exit_code == 0, result.output
    assert empty >= 1  # the case that crashed `load_prior`
    assert lanes.get("completed", 0) > 0 and "failed" not in lanes
    assert (reports / "latest" / "index.html").exists()
    assert "report: " in result.output.splitlines()[-1]


def test_a_cut_of_one_vessel_stops_before_training_with_one_line(tmp_path):
    path, _ = write_cut(cut_named("salish-seattle-piers"), tmp_path / "inputs")
    result = run_cli(path, tmp_path / "data", tmp_path / "reports")
    assert result.exit_code == 1
    errors = [line for line in result.output.splitlines() if line.startswith("error: ")]
    assert len(errors) == 1 and errors[0].startswith("error: not enough data: "), result.output
    assert "segments.min_duration_h" in errors[0] or "clean.min_points" in errors[0]
    assert "unexpected" not in result.output
    assert not (tmp_path / "data" / "runs").exists()  # nothing trained


def _ensemble_and_members(data):
    keys = "architecture, size, target, context, physics_order, lam, horizon"
    (ensemble, *point) = query(
        data, f"select run_id, {keys} from runs where kind = 'ensemble' order by run_id"
    )[0]
    names = [k.strip() for k in keys.split(",")]
    same = " and ".join(f"{k} = ${k}" for k in names)
    params = dict(zip(names, point, strict=True))
    members = query(data, f"select run_id from runs where kind = 'model' and {same}", params)
    return ensemble, [m for (m,) in members]


def test_a_failed_run_is_reported_with_its_evidence_and_cleared_by_a_good_rerun(bay):
    root, data, reports, _, _, _ = bay
    ensemble, members = _ensemble_and_members(data)
    kept = root / "kept"
    kept.mkdir()
    for member in members:  # a real failure: the seed mean cannot load its members' weights
        model = data / "runs" / member / "model.pt"
        shutil.copyfile(model, kept / f"{member}.pt")
        model.unlink()  # a new file, not the same inode: a hard-linked copy stays whole
        model.write_bytes(b"not a torch file")
    shutil.rmtree(data / "runs" / ensemble)
    result = run_cli(None, data, reports)
    assert result.exit_code == 1, result.output
    lines = result.output.splitlines()
    assert any(line.startswith(f"failed run {ensemble}: ") for line in lines), result.output
    assert any(line.startswith("error: 1 of ") and ensemble in line for line in lines)
    assert lines[-1].startswith("report (of every run that completed): ")
    evidence = data / "runs" / ensemble / "error.log"
    assert "Traceback" in evidence.read_text() and "not a torch file" not in lines[-1]
    html = (reports / "latest" / "index.html").read_text()
    first_screen = html[html.index('<section id="first-screen">') :][:4000]
    assert 'id="failed-runs"' in first_screen and ensemble in first_screen
    row = query(data, "select status, error_log from runs where run_id = $r", {"r": ensemble})
    assert row == [("failed", str(evidence))]
    status = CliRunner().invoke(app, ["status", "--config", str(SWEEP), "--data-dir", str(data)])
    assert f"failed: {ensemble}: " in status.output

    for member in members:
        shutil.copyfile(kept / f"{member}.pt", data / "runs" / member / "model.pt")
    again = run_cli(None, data, reports)
    assert again.exit_code == 0, again.output
    assert not evidence.exists() and (data / "runs" / ensemble / "result.json").exists()
    row = query(data, "select status, error_log from runs where run_id = $r", {"r": ensemble})
    assert row == [("completed", None)]
    assert 'id="failed-runs"' not in (reports / "latest" / "index.html").read_text()
