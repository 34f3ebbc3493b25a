"""The window errors comparisons are paired on, and `fct_comparisons`, from hand-written runs."""

import math

import pytest

from tasks import warehouse
from tasks.evaluate.comparison_mart import build_comparisons
from tests.sql.marts.test_results_marts import EMPTY_PREDICTIONS, add_run, create_result_tables

R = 6371000.0
STEP_M = R * math.radians(0.001)  # a 0.001° error in latitude, in metres


@pytest.fixture
def errors(con):
    create_result_tables(con)
    add_run(con, "b-cv", "baseline", "cv", "none", 0, 0.0, val_ade_m=500, ade_m=400)
    add_run(con, "m0", "model", "lstm", "residual", 0, 0.0, val_ade_m=450, ade_m=300)
    add_run(con, "m1a", "model", "lstm", "residual", 1, 0.01, val_ade_m=440, ade_m=300)
    add_run(con, "m1b", "model", "lstm", "residual", 1, 0.1, val_ade_m=460, ade_m=300)
    con.sql(
        "select * from (values (1, 211000001, 70), (2, 211000002, 31)) "
        "as s(segment_id, mmsi, ship_type)"
    ).create("fct_segments")
    con.sql(
        "select * from (values (10, 1, 'begin', 'straight'), (11, 1, null, 'turning'), "
        "(20, 2, 'middle', 'straight')) as w(window_id, segment_id, case2_position, manoeuvre)"
    ).create("fct_windows")
    con.sql(EMPTY_PREDICTIONS).create("stg_predictions")
    for run_id, scale in (("b-cv", 3.0), ("m0", 2.0), ("m1a", 1.0), ("m1b", 9.0)):
        for window_id in (10, 11, 20):
            for step in (1, 2, 3):  # errors of 1, 2, 3 steps of 0.001° × scale
                con.execute(
                    "insert into stg_predictions values ($r, $w, $s, $lat, 0.0, 0.0, 0.0)",
                    {"r": run_id, "w": window_id, "s": step, "lat": 0.001 * step * scale},
                )
    for stem in ("fct_selected_runs", "fct_best_baselines"):
        warehouse.build(con, stem, {})
    return con


def test_window_errors_are_ade_and_fde_per_selected_run_with_the_vessel(errors):
    rows = warehouse.run_query(errors, "int_comparison_errors", {}).to_pylist()
    assert {r["lam"] for r in rows if r["physics_order"] == 1} == {
        0.01
    }  # only the λ chosen on validation
    m0 = {r["window_id"]: r for r in rows if r["physics_order"] == 0 and r["kind"] == "model"}
    assert m0[10]["ade_m"] == pytest.approx(2 * 2 * STEP_M)  # mean of 2, 4, 6 steps
    assert m0[10]["fde_m"] == pytest.approx(6 * STEP_M)
    assert (m0[10]["in_case2"], m0[11]["in_case2"], m0[20]["in_case2"]) == (True, False, True)
    assert (m0[10]["mmsi"], m0[20]["mmsi"]) == (211000001, 211000002)
    assert len(rows) == 3 * 3  # three selected runs (two orders and cv) × three windows


def test_fct_comparisons_holds_the_paired_differences(errors):
    assert build_comparisons(errors) == 3 * 2 * 2  # (1 vs 0, 0 vs cv, 1 vs cv) × cases × metrics
    rows = errors.execute(
        'select treatment, control, "case", metric, mean_diff_m, vessels, windows, seeds '
        "from fct_comparisons where metric = 'ade' order by all"
    ).fetchall()
    first_vs_none = [r for r in rows if r[:3] == ("first order", "no physics", "case1")]
    assert first_vs_none[0][4] == pytest.approx(-2 * STEP_M)  # ADE 2 steps against 4
    assert first_vs_none[0][5:] == (2, 3, 1)
    case2 = [r for r in rows if r[:3] == ("no physics", "cv", "case2")]
    assert case2[0][4] == pytest.approx(-2 * STEP_M) and case2[0][6] == 2


def test_a_split_too_small_for_any_verdict_says_so(errors):
    from tasks.report.verdict import unreachable_verdicts

    build_comparisons(errors)
    (warning,) = unreachable_verdicts(errors)  # 2 vessels: the smallest p is 0.5
    assert "With 2 test vessels the smallest two-sided signed-rank p is 0.5" in warning
    assert "12 comparisons" in warning
    assert set(r[0] for r in errors.execute("select verdict from fct_comparisons").fetchall()) == {
        "no clear difference"
    }
