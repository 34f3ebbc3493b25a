"""The smoke grid end to end under Prefect's harness: runs on 2 workers, metrics, report."""

import html as html_lib
import json
import re
import shutil
import subprocess
from pathlib import Path

import polars as pl
import pytest

from flows.ingest import ingest_flow
from flows.prepare import prepare_flow
from flows.report import report_flow
from flows.train_grid import train_flow
from tasks import warehouse
from tasks.config import load_config
from tasks.samples import bundled_sample_path
from tasks.train.evaluate import build_metrics
from tasks.train.grid import expand_grid
from tests.configs import edited_config
from tests.conftest import CONFIGS

SMOKE = str(CONFIGS / "smoke.toml")


@pytest.fixture(scope="module")
def trained(tmp_path_factory):
    data = tmp_path_factory.mktemp("smoke")
    ingest_flow([str(bundled_sample_path())], SMOKE, str(data))
    prepare_flow(SMOKE, str(data))
    outcome = train_flow(SMOKE, str(data))
    return data, outcome


def query(data_dir, sql, params=None):
    con = warehouse.connect(data_dir, read_only=True)
    try:
        return con.execute(sql, params or {}).fetchall()
    finally:
        con.close()


def test_every_run_is_trained_recorded_and_scored(trained):
    data, outcome = trained
    config = load_config(SMOKE)
    planned = expand_grid(config, outcome["data_version"])
    assert outcome["runs"] == len(planned) == 2 * 2 * (1 + 2 * 2)
    assert outcome["trained"] == len(planned)
    status = dict(query(data, "select status, count(*) from runs group by 1"))
    assert status == {"completed": len(planned) + 3}  # + the stationary, CV and CTRA baselines
    kinds = dict(query(data, "select kind, count(*) from runs group by 1"))
    assert kinds == {"model": len(planned), "baseline": 3}
    epochs = query(data, "select count(distinct run_id), min(epoch), max(epoch) from run_epochs")
    assert epochs == [(len(planned), 1, 2)]
    per_run = query(data, "select run_id, count(*) from metrics group by 1 having count(*) <> 2")
    assert per_run == []
    assert query(data, "select count(distinct run_id) from metrics") == [(len(planned) + 3,)]
    cases = query(
        data, 'select "case", min(windows), max(windows) from metrics group by 1 order by 1'
    )
    assert cases[0][0] == "case1" and cases[1][0] == "case2" and cases[1][2] < cases[0][1]
    assert query(data, "select count(*) from metric_steps where step = 5") == [
        (2 * (len(planned) + 3),)
    ]
    results = query(
        data,
        "select count(*), count(ade_reduction_pct), count(skill_pct) from fct_results "
        "where \"case\" = 'case1'",
    )
    assert results == [(2 * 2 * 3 + 3, 2 * 2 * 3, 2 * 2 * 3 + 3)]


def test_a_rerun_trains_nothing(trained):
    data, outcome = trained
    again = train_flow(SMOKE, str(data))
    assert again["trained"] == 0 and again["runs"] == outcome["runs"]


def test_lambda_selection_ignores_test_targets(trained, tmp_path):
    data, outcome = trained
    before = query(data, "select * from selected_runs order by all")
    ade_before = query(data, "select sum(ade_m) from metrics")
    folders = [
        Path(f) for (f,) in query(data, "select folder from runs where status = 'completed'")
    ]
    for folder in folders:  # keep a copy, shuffle the observed test positions
        shutil.copy(folder / "predictions.parquet", tmp_path / f"{folder.name}.parquet")
        frame = pl.read_parquet(folder / "predictions.parquet")
        shuffled = frame.with_columns(pl.col("lat_true", "lon_true").shuffle(seed=1))
        shuffled.write_parquet(folder / "predictions.parquet")
    try:
        con = warehouse.connect(data)
        build_metrics(con)
        after = con.execute("select * from selected_runs order by all").fetchall()
        ade = con.execute("select sum(ade_m) from metrics").fetchall()
        con.close()
        assert after == before
        assert ade != ade_before  # the test metrics did change; the selection did not
    finally:
        for folder in folders:
            shutil.copy(tmp_path / f"{folder.name}.parquet", folder / "predictions.parquet")
        con = warehouse.connect(data)
        build_metrics(con)
        con.close()


def test_plan_lists_runs_without_training(trained):
    data, _ = trained
    plan = train_flow(SMOKE, str(data), plan_only=True)
    assert plan["trained"] == 0 and "20 runs, 20 done, 0 to train" in plan["plan"]


def test_plan_says_why_runs_are_to_be_trained_again(trained, tmp_path):
    data, _ = trained
    config = tmp_path / "longer.toml"
    edited_config(Path(SMOKE), config, {"train": {"epochs": 3}})
    plan = train_flow(str(config), str(data), plan_only=True)["plan"]
    assert "20 runs, 0 done, 20 to train" in plan
    rows = [line for line in plan.splitlines() if "to train:" in line]
    assert len(rows) == 20 and all("train.epochs 2 → 3" in line for line in rows)


@pytest.fixture(scope="module")
def report(trained, tmp_path_factory):
    data, _ = trained
    return Path(report_flow(SMOKE, str(data), str(tmp_path_factory.mktemp("build"))))


TABLES = [
    "sources",
    "splits",
    "removals",
    "gates",
    "headline",
    "horizons",
    "cases",
    "errors",
    "orders",
    "baselines",
    "reduction",
]
PLOTS = ["forest", "box", "steps", "lambda", "map", "epochs", "tracks"]
PROBE = """<script>
const rect = (s) => { const e = document.querySelector(s); return e ? e.getBoundingClientRect() : null; };
document.body.dataset.probe = JSON.stringify({
  verdict: rect("#verdict .verdict").bottom, table: rect("table").top, height: window.innerHeight,
  forest: document.querySelectorAll("#plot-forest svg rect").length,
  map: document.querySelectorAll("#plot-map svg polyline").length,
});
</script>"""


def test_report_is_self_contained_and_complete(report):
    html = report.read_text()
    assert (report.parent.parent / "latest").resolve() == report.parent.resolve()
    for table in TABLES:
        assert f'id="table-{table}"' in html
    for plot in PLOTS:
        assert f'id="plot-{plot}"' in html
    assert html.count("<svg") >= 7
    assert len(html.encode()) < 2_000_000
    assert (
        "http://" not in html.replace("http://www.w3.org/2000/svg", "") and "https://" not in html
    )


def test_the_report_leads_with_the_verdict_and_writes_its_tables_as_csv(trained, report):
    data, _ = trained
    html = report.read_text()
    assert html.index('id="verdict"') < html.index("<table")
    assert html.index('id="physics-verdicts"') < html.index("<table")
    assert (
        "One seed only" in html and "fewer than 10" in html
    )  # the smoke grid: 1 seed, few vessels
    assert html.index('id="results"') < html.index('id="quality"')
    results = pl.read_csv(report.parent / "results.csv")
    comparisons = pl.read_csv(report.parent / "comparisons.csv")
    assert results.height == query(data, "select count(*) from fct_results")[0][0]
    assert comparisons.height == query(data, "select count(*) from fct_comparisons")[0][0]
    assert set(comparisons["verdict"]) <= {"better", "worse", "no clear difference"}


def test_every_selected_model_is_compared_with_no_physics_and_the_best_baseline(trained):
    data, _ = trained
    configs = 2 * 2 * 3  # architectures × targets × physics orders, λ chosen on validation
    per_case_metric = configs + 2 * 2 * 3  # + first/second vs none and second vs first
    count, low_power, holm_ok = query(
        data,
        "select count(*), bool_and(low_power), bool_and(p_holm >= p_value) from fct_comparisons",
    )[0]
    assert count == per_case_metric * 2 * 2 and low_power and holm_ok
    seeds = query(data, "select distinct seeds from fct_comparisons")
    assert seeds == [(1,)]


def chromium() -> str | None:
    return shutil.which("chromium") or shutil.which("chromium-browser")


def test_report_in_headless_chromium_without_network(report):
    import os

    browser = chromium()
    if browser is None:
        if os.environ.get("CI") == "true":
            pytest.fail("chromium is missing in CI (.ci/run installs it)")
        pytest.skip("chromium is not installed")
    flags = [
        browser,
        "--headless",
        "--no-sandbox",
        "--disable-gpu",
        "--disable-background-networking",
        "--disable-component-update",
        "--disable-sync",
        "--no-first-run",
        "--disable-quic",
        "--proxy-server=127.0.0.1:9",
        "--proxy-bypass-list=<-loopback>",
        "--enable-logging=stderr",
        f"--user-data-dir={report.parent / '.chromium'}",
    ]
    probe = report.parent / "probe.html"  # the report plus a script that measures its layout
    probe.write_text(report.read_text().replace("</body>", PROBE + "</body>"))
    dom = subprocess.run(
        [*flags, "--window-size=1400,900", "--dump-dom", probe.as_uri()],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert dom.returncode == 0
    for table in TABLES:
        assert f'id="table-{table}"' in dom.stdout
    for plot in PLOTS:
        assert f'id="plot-{plot}"' in dom.stdout
    assert "CONSOLE" not in dom.stderr  # no console messages, errors included
    found = re.search(r'data-probe="([^"]*)"', dom.stdout)
    assert found, "the layout probe did not run"
    layout = json.loads(html_lib.unescape(found.group(1)))
    assert layout["verdict"] <= layout["height"] <= 900  # the verdict is on the first screen
    assert layout["verdict"] < layout["table"]  # and above the first table
    assert layout["forest"] >= 3 and layout["map"] >= 10  # intervals drawn, tracks drawn
    shot = report.parent / "screenshot.png"
    subprocess.run(
        [*flags, "--window-size=1400,900", f"--screenshot={shot}", report.as_uri()],
        capture_output=True,
        timeout=120,
    )
    assert shot.exists() and shot.stat().st_size > 10_000
    shutil.rmtree(report.parent / ".chromium", ignore_errors=True)


def test_status_counts_finished_runs_and_finds_the_report(trained, report):
    from tasks.report.status import describe_status

    data, outcome = trained
    con = warehouse.connect(data, read_only=True)
    try:
        text = describe_status(con, data, load_config(SMOKE), report.parent.parent)
    finally:
        con.close()
    assert "2020-12: 1 file(s)" in text
    assert f"data version: {outcome['data_version']}" in text
    assert "20 runs — 20 finished, 0 failed, 0 missing" in text
    assert str(report.resolve()) in text


def test_predict_with_the_best_run_on_a_new_day(trained, tmp_path):
    from typer.testing import CliRunner

    from flows.cli import app
    from tasks.samples import sample_dir

    data, outcome = trained
    out = tmp_path / "next.parquet"
    day = sample_dir() / "NYHarbor_2020_12_08.traj"
    result = CliRunner().invoke(
        app,
        [
            "predict",
            "--run",
            "best",
            "--input",
            str(day),
            "--out",
            str(out),
            "--config",
            SMOKE,
            "--data-dir",
            str(data),
        ],
    )
    assert result.exit_code == 0, result.output
    frame = pl.read_parquet(out)
    predicted = frame.filter(pl.col("status") == "predicted")
    skipped = frame.filter(pl.col("status") == "skipped")
    assert predicted.height > 0 and skipped.height > 0
    assert predicted.group_by("mmsi").len()["len"].unique().to_list() == [5]  # the smoke horizon
    assert (
        predicted["lat"].is_between(40.0, 41.5).all()
        and predicted["lon"].is_between(-75.0, -73.0).all()
    )
    assert skipped["reason"].null_count() == 0
    from tasks.ingest.readers import parse_positions, read_raw
    from tasks.ingest.sources import TRACKTABLE

    vessels = parse_positions(read_raw(day, TRACKTABLE), TRACKTABLE, day.name).frame["mmsi"]
    assert set(frame["mmsi"]) == set(vessels)  # every vessel is predicted or listed as skipped
    best = query(
        data,
        "select run_id from runs where kind = 'model' order by val_ade_m limit 1",
    )
    assert frame["run_id"].unique().to_list() == [best[0][0]]
    assert frame["data_version"].unique().to_list() == [outcome["data_version"]]


def test_predict_shapes_the_input_as_the_runs_data_was_not_as_the_config_says_now(
    trained, tmp_path
):
    from typer.testing import CliRunner

    from flows.cli import app
    from tasks.samples import sample_dir

    data, _ = trained
    later = tmp_path / "later.toml"
    changes = {"interpolate": {"step_s": 60.0}, "windows": {"input_steps": 30}}
    edited_config(Path(SMOKE), later, changes)
    day = sample_dir() / "NYHarbor_2020_12_08.traj"
    frames = []
    for name, config in (("now", SMOKE), ("later", str(later))):
        out = tmp_path / f"{name}.parquet"
        args = ["predict", "--run", "best", "--input", str(day), "--out", str(out)]
        result = CliRunner().invoke(app, [*args, "--config", config, "--data-dir", str(data)])
        assert result.exit_code == 0, result.output
        frames.append(pl.read_parquet(out).sort("mmsi", "step"))
    assert frames[0].equals(frames[1])
    steps = (
        frames[1]
        .filter(pl.col("status") == "predicted")
        .group_by("mmsi")
        .agg(pl.col("ts").diff().dt.total_seconds().drop_nulls().unique().alias("gaps"))
    )
    assert steps["gaps"].explode().unique().to_list() == [120]  # the data's 2-minute step


def test_a_run_with_nothing_new_points_at_the_report_of_these_runs(trained, report, tmp_path):
    from flows.pipeline import pipeline_flow

    data, _ = trained
    decoy = tmp_path / "build" / "latest"  # another data dir's latest report: not this one's
    decoy.mkdir(parents=True)
    (decoy / "index.html").write_text("another data dir's report")
    outcome = pipeline_flow([], SMOKE, str(data), str(tmp_path / "build"))
    assert outcome["nothing_to_do"] and outcome["trained"] == 0
    assert outcome["report"] == str(report.resolve())
