"""The verdict's model is chosen on validation with intervals over vessels, not by one point."""

import pytest

from tasks import warehouse
from tasks.evaluate.choice import build_choice
from tasks.report.verdict import verdicts
from tests.sql.marts.test_results_marts import add_run, create_result_tables

# one validation vessel with 1,000 windows, five with 20: the window mean is mostly vessel 1
DOMINATED = {1: 1000, 2: 20, 3: 20, 4: 20, 5: 20, 6: 20}
EVEN = dict.fromkeys(DOMINATED, 100)
WINDOWS = dict(DOMINATED)


def _vessels(con, run_id: str, ade_by_vessel: dict[int, float]) -> None:
    for mmsi, ade in ade_by_vessel.items():
        con.execute(
            "insert into run_validation_vessels values ($r, $m, $w, $s)",
            {"r": run_id, "m": mmsi, "w": WINDOWS[mmsi], "s": WINDOWS[mmsi] * ade},
        )


def _window_mean(ade_by_vessel: dict[int, float]) -> float:
    return sum(WINDOWS[m] * a for m, a in ade_by_vessel.items()) / sum(WINDOWS.values())


@pytest.fixture(autouse=True)
def _dominated_windows():
    WINDOWS.clear()
    WINDOWS.update(DOMINATED)


def _grid(con, lanes: dict[int, float], plain: dict[int, float]) -> None:
    """The cv baseline and two seed ensembles, with and without the lanes context; on test the
    plain model is the better one (300 m against 450 m)."""
    create_result_tables(con)
    add_run(con, "b-cv", "baseline", "cv", "none", 0, 0.0, val_ade_m=500, ade_m=400)
    for run_id, context, val, test in (
        ("e-lanes", "lanes", lanes, 450),
        ("e-none", "none", plain, 300),
    ):
        add_run(
            con,
            run_id,
            "ensemble",
            "lstm",
            "residual",
            0,
            0.0,
            _window_mean(val),
            test,
            context=context,
        )
        _vessels(con, run_id, val)
    for stem in ("fct_selected_runs", "fct_best_baselines", "fct_results"):
        warehouse.build(con, stem, {})
    build_choice(con)


def _verdict(con) -> tuple[str, float]:
    row = warehouse.run_query(con, "report_verdicts", {}).to_pylist()[0]
    return row["context"], row["ade_m"]


def test_one_vessel_that_dominates_validation_does_not_choose_the_verdict(con):
    lanes = {1: 100.0, 2: 500.0, 3: 520.0, 4: 480.0, 5: 510.0, 6: 490.0}
    plain = {1: 150.0, 2: 300.0, 3: 310.0, 4: 290.0, 5: 305.0, 6: 295.0}
    _grid(con, lanes, plain)
    assert _window_mean(lanes) < _window_mean(plain)  # the point rule would pick the lanes model
    assert _verdict(con) == ("none", 300.0)  # its lead is one vessel's: a tie, to fewer inputs
    choice = con.sql("select context, tied, shared_vessels, effective from fct_verdict_choice")
    context, tied, shared, effective = choice.fetchall()[0]
    assert (context, tied, shared) == ("none", 2, 6) and effective == pytest.approx(1.2, abs=0.01)


def test_without_validation_vessels_the_verdict_is_the_lowest_validation_ade(con):
    lanes = {1: 100.0, 2: 500.0, 3: 520.0, 4: 480.0, 5: 510.0, 6: 490.0}
    plain = {1: 150.0, 2: 300.0, 3: 310.0, 4: 290.0, 5: 305.0, 6: 295.0}
    _grid(con, lanes, plain)
    con.execute("delete from run_validation_vessels")  # runs from before they were kept
    build_choice(con)
    assert con.sql("select count(*) from fct_verdict_choice").fetchall() == [(0,)]
    assert _verdict(con) == ("lanes", 450.0)


@pytest.mark.parametrize("lanes_gain", [8.0, 60.0])
def test_the_model_with_more_inputs_must_win_by_its_interval(con, lanes_gain):
    WINDOWS.update(EVEN)
    plain = {1: 300.0, 2: 320.0, 3: 280.0, 4: 310.0, 5: 290.0, 6: 305.0}
    noise = [+10.0, -30.0, +5.0, -25.0, +20.0, +20.0]  # the lanes model's scatter: mean 0, sd 21 m
    lanes = {m: a - lanes_gain + n for (m, a), n in zip(plain.items(), noise, strict=True)}
    _grid(con, lanes, plain)
    context, _ = _verdict(con)
    # 8 m better on average with 21 m of scatter: a tie, and the tie goes to fewer inputs;
    # 60 m better with the same scatter: the lanes model earns its place
    assert context == ("none" if lanes_gain == 8.0 else "lanes")


@pytest.mark.parametrize("model_gain", [10.0, 120.0])
def test_a_model_not_clearly_ahead_of_the_best_baseline_on_validation_leaves_the_verdict_to_it(
    con, model_gain
):
    WINDOWS.update(EVEN)
    plain = {1: 300.0, 2: 320.0, 3: 280.0, 4: 310.0, 5: 290.0, 6: 305.0}
    lanes = {m: a + 40.0 for m, a in plain.items()}  # clearly worse: the plain model is chosen
    _grid(con, lanes, plain)
    scatter = [+60.0, -60.0, +50.0, -50.0, +40.0, -40.0]
    cv = {m: a + model_gain + n for (m, a), n in zip(plain.items(), scatter, strict=True)}
    _vessels(con, "b-cv", cv)
    build_choice(con)
    row = warehouse.run_query(con, "report_verdicts", {}).to_pylist()[0]
    # 10 m ahead of cv with ±55 m of scatter over six vessels: the verdict is cv (400 m on test,
    # though the model scores 300 m there: validation could not show it); 120 m ahead: the model
    assert (row["kind"], row["architecture"], row["ade_m"]) == (
        ("baseline", "cv", 400.0) if model_gain == 10.0 else ("ensemble", "lstm", 300.0)
    )
    said = verdicts(con, 120.0)[0]
    if model_gain == 10.0:
        assert "the verdict is the baseline itself" in said["sentence"]
        assert "use constant velocity" in said["warning"] and "1 of 2 models" in said["warning"]
    else:
        assert "the best model (chosen on validation) is lstm basic" in said["sentence"]
