"""The smoke grid end to end under Prefect's harness: runs on 2 workers, metrics, report."""

import re
import shutil
from pathlib import Path

import polars as pl
import pytest

from flows.train_grid import train_flow
from tasks import warehouse
from tasks.config import load_config
from tasks.evaluate.scoring import build_metrics
from tasks.train.grid import expand_grid
from tests.configs import edited_config
from tests.flows.smoke import PLOTS, SMOKE, TABLES, query

pytestmark = pytest.mark.slow  # trains models


def test_every_run_is_trained_recorded_and_scored(trained):
    data, outcome = trained
    config = load_config(SMOKE)
    planned = expand_grid(config, outcome["data_version"])
    assert outcome["runs"] == len(planned) == 2 * 2 * (1 + 2 * 2)
    assert outcome["trained"] == len(planned)
    status = dict(query(data, "select status, count(*) from runs group by 1"))
    assert status == {"completed": len(planned) + 4}  # + stationary, CV, CTRA and lanes
    kinds = dict(query(data, "select kind, count(*) from runs group by 1"))
    assert kinds == {"model": len(planned), "baseline": 4}
    epochs = query(data, "select count(distinct run_id), min(epoch), max(epoch) from run_epochs")
    assert epochs == [(len(planned), 1, 2)]
    per_run = query(
        data, "select run_id, count(*) from fct_metrics group by 1 having count(*) <> 2"
    )
    assert per_run == []
    assert query(data, "select count(distinct run_id) from fct_metrics") == [(len(planned) + 4,)]
    cases = query(
        data, 'select "case", min(windows), max(windows) from fct_metrics group by 1 order by 1'
    )
    assert cases[0][0] == "case1" and cases[1][0] == "case2" and cases[1][2] < cases[0][1]
    assert query(data, "select count(*) from fct_metric_steps where step = 5") == [
        (2 * (len(planned) + 4),)
    ]
    results = query(
        data,
        "select count(*), count(ade_reduction_pct), count(skill_pct) from fct_results "
        "where \"case\" = 'case1'",
    )
    assert results == [(2 * 2 * 3 + 4, 2 * 2 * 3, 2 * 2 * 3 + 4)]
    calibration = query(
        data,
        "select count(distinct run_id), count(*), min(coverage_50), max(coverage_90),"
        " bool_and(coverage_90 >= coverage_50), bool_and(area_90_km2 > area_50_km2)"
        " from fct_calibration",
    )
    assert calibration[0][:2] == (len(planned) + 4, 5 * (len(planned) + 4))  # every run, step
    assert calibration[0][2] > 0.0 and calibration[0][3] <= 1.0 and all(calibration[0][4:])


def test_a_rerun_trains_nothing(trained):
    data, outcome = trained
    again = train_flow(load_config(SMOKE), data)
    assert again["trained"] == 0 and again["runs"] == outcome["runs"]


def test_lambda_selection_ignores_test_targets(trained, tmp_path):
    data, outcome = trained
    before = query(data, "select * from fct_selected_runs order by all")
    ade_before = query(data, "select sum(ade_m) from fct_metrics")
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
        after = con.execute("select * from fct_selected_runs order by all").fetchall()
        ade = con.execute("select sum(ade_m) from fct_metrics").fetchall()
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
    plan = train_flow(load_config(SMOKE), data, plan_only=True)
    assert plan["trained"] == 0 and "20 runs, 20 done, 0 to train" in plan["plan"]


def test_plan_says_why_runs_are_to_be_trained_again(trained, tmp_path):
    data, _ = trained
    config = tmp_path / "longer.toml"
    edited_config(Path(SMOKE), config, {"train": {"epochs": 3}})
    plan = train_flow(load_config(config), data, plan_only=True)["plan"]
    assert "20 runs, 0 done, 20 to train" in plan
    rows = [line for line in plan.splitlines() if "to train:" in line]
    assert len(rows) == 20 and all("train.epochs 2 → 3" in line for line in rows)


def test_report_is_self_contained_and_complete(report):
    html = report.read_text()
    assert (report.parent.parent / "latest").resolve() == report.parent.resolve()
    for table in TABLES:
        assert f'id="table-{table}"' in html
    for plot in PLOTS:
        assert f'id="plot-{plot}"' in html
    assert html.count('class="plotly-graph-div"') >= 8
    assert html.count("<script") == 1 + html.count('class="plotly-graph-div"')  # + plotly.js
    assert not re.search(r"""<(script|link|img)[^>]+(src|href)=["']?https?:""", html)
    assert len(html.encode()) < 8_000_000


def test_the_report_leads_with_the_verdict_and_writes_its_tables_as_csv(trained, report):
    data, _ = trained
    html = report.read_text()
    assert html.index('id="headline"') < html.index('id="plot-skill"') < html.index("<table")
    assert html.index('id="table-physics"') < html.index('id="verdict"')  # full text folded
    assert html.index('id="physics-verdicts"') < html.index('id="results"')
    regions = re.search(r"Its calibrated 90 % regions 10 minutes ahead held ([\d.]+) %", html)
    assert regions and 50.0 <= float(regions[1]) <= 100.0
    assert html.index("calibrated 90 % regions") < html.index('id="results"')
    holm = re.search(r"Holm correction over (\d+) comparisons", html)
    errors = "select count(*) from fct_comparisons where metric in ('ade', 'fde')"
    assert holm and int(holm[1]) == query(data, errors)[0][0]  # the error verdicts' family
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
    assert count == per_case_metric * 2 * 4 and low_power and holm_ok  # ade, fde, area_90, nll
    seeds = query(data, "select distinct seeds from fct_comparisons")
    assert seeds == [(1,)]
