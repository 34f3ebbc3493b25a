"""`fct_metrics` and `fct_metric_steps` on hand-written predictions: ADE, FDE, Case 2, MAE and MSE."""

import math

import pytest

from tasks import warehouse
from tests.sql.marts.test_results_marts import EMPTY_PREDICTIONS

R = 6371000.0
STEP_M = R * math.radians(0.001)  # a 0.001° error in latitude, in metres


@pytest.fixture
def predicted(con):
    con.sql(
        "select * from (values (10, 'begin'), (11, null), (12, 'end')) "
        "as w(window_id, case2_position)"
    ).create("fct_windows")
    con.sql(EMPTY_PREDICTIONS).create("stg_predictions")
    # window 10 errs 1, 5, 2 steps of 0.001° (its worst step is not its last), window 11 errs
    # 3 at every step, window 12 errs 0, 0, 4; rows are inserted out of step order
    errors = {10: (1, 5, 2), 11: (3, 3, 3), 12: (0, 0, 4)}
    for window_id, by_step in errors.items():
        for step in (3, 1, 2):
            con.execute(
                "insert into stg_predictions values ('r', $w, $s, $lat, 0.0, 0.0, 0.0)",
                {"w": window_id, "s": step, "lat": 0.001 * by_step[step - 1]},
            )
    warehouse.build(con, "fct_metrics", {})
    warehouse.build(con, "fct_metric_steps", {})
    return con


def metric(con, case: str, column: str) -> float:
    query = f"select {column} from fct_metrics where run_id = 'r' and \"case\" = $c"
    return con.execute(query, {"c": case}).fetchall()[0][0]


def test_fde_is_the_error_at_the_last_step_not_the_largest(predicted):
    # last steps: 2, 3, 4 → mean 3 steps; the largest errors (5, 3, 4) would give 4
    assert metric(predicted, "case1", "fde_m") == pytest.approx(3 * STEP_M)


def test_ade_is_the_mean_over_windows_of_each_windows_mean_step_error(predicted):
    window_means = [8 / 3, 3, 4 / 3]
    assert metric(predicted, "case1", "ade_m") == pytest.approx(sum(window_means) / 3 * STEP_M)
    spread = math.sqrt(sum((m - 7 / 3) ** 2 for m in window_means) / 2) * STEP_M
    assert metric(predicted, "case1", "ade_std_m") == pytest.approx(spread)


def test_case2_holds_only_the_begin_middle_and_end_windows(predicted):
    assert metric(predicted, "case1", "windows") == 3
    assert metric(predicted, "case2", "windows") == 2  # window 11 is in no Case 2 position
    assert metric(predicted, "case2", "fde_m") == pytest.approx((2 + 4) / 2 * STEP_M)


def test_mae_and_mse_are_in_degrees_per_coordinate(predicted):
    errors_deg = [e * 0.001 for e in (1, 5, 2, 3, 3, 3, 0, 0, 4)]
    window_mae = [sum(errors_deg[i : i + 3]) / 3 for i in (0, 3, 6)]
    window_mse = [sum(e * e for e in errors_deg[i : i + 3]) / 3 for i in (0, 3, 6)]
    assert metric(predicted, "case1", "mae_lat") == pytest.approx(sum(window_mae) / 3)
    assert metric(predicted, "case1", "mse_lat") == pytest.approx(sum(window_mse) / 3)
    assert metric(predicted, "case1", "mae_lon") == 0.0


def test_metric_steps_averages_each_step_over_the_windows_of_the_case(predicted):
    rows = predicted.execute(
        'select "case", step, error_m, windows from fct_metric_steps order by all'
    ).fetchall()
    expected = {
        ("case1", 1): (4 / 3, 3),
        ("case1", 2): (8 / 3, 3),
        ("case1", 3): (3.0, 3),
        ("case2", 1): (0.5, 2),
        ("case2", 2): (2.5, 2),
        ("case2", 3): (3.0, 2),
    }
    assert [(c, s) for c, s, _, _ in rows] == list(expected)
    for case, step, error_m, windows in rows:
        steps, count = expected[case, step]
        assert error_m == pytest.approx(steps * STEP_M) and windows == count
