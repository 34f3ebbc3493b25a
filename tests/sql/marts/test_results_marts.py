"""λ selection, the best baseline and skill, on hand-written runs and metrics."""

import pytest

from tasks import warehouse
from tasks.evaluate.choice import build_choice
from tasks.runs.record import create_run_tables

RUN = {
    "size": "basic",
    "horizon": 15,
    "seed": 0,
    "earth": "small_angle",
    "kinematics": "hold",
    "frame": "course",
    "step_inputs": True,
    "position_inputs": True,
    "data_version": "v1",
    "status": "completed",
    "finished_at": "2026-12-13 00:00:00",
}


def add_run(
    con, run_id, kind, architecture, target, order, lam, val_ade_m, ade_m, seed=0, **fields
):
    row = (
        RUN
        | fields
        | {
            "run_id": run_id,
            "kind": kind,
            "architecture": architecture,
            "target": target,
            "physics_order": order,
            "lam": lam,
            "val_ade_m": val_ade_m,
            "seed": seed,
        }
    )
    names = ", ".join(f'"{k}"' for k in row)
    con.execute(f"insert into runs ({names}) values ({', '.join(f'${k}' for k in row)})", row)
    for case, scale in (("case1", 1.0), ("case2", 1.5)):
        con.execute(
            "insert into fct_metrics values ($r, $c, 100, $a, 1.0, $f, 1.0, 0.0, 0.0, 0.0, 0.0)",
            {"r": run_id, "c": case, "a": ade_m * scale, "f": 2 * ade_m * scale},
        )
    con.execute("insert into evaluated_runs values ($r)", {"r": run_id})


EMPTY_PREDICTIONS = (
    "select ''::varchar as run_id, 0::bigint as window_id, 0 as step, 0::double as lat, "
    "0::double as lon, 0::double as lat_true, 0::double as lon_true limit 0"
)
EMPTY_METRICS = (
    "select ''::varchar as run_id, ''::varchar as \"case\", 0::bigint as windows, "
    + ", ".join(
        f"0::double as {name}"
        for name in ("ade_m", "ade_std_m", "fde_m", "fde_std_m", "mae_lat", "mae_lon")
        + ("mse_lat", "mse_lon")
    )
    + " limit 0"
)


def create_result_tables(con) -> None:
    """`runs`, `run_epochs`, an empty `fct_metrics` and `evaluated_runs`, as evaluation leaves them."""
    create_run_tables(con)
    con.sql(EMPTY_METRICS).create("fct_metrics")
    con.sql("select ''::varchar as run_id limit 0").create("evaluated_runs")


@pytest.fixture
def results(con):
    create_result_tables(con)
    # cv is best on validation; ctra scores better on test but must not be chosen
    add_run(con, "b-cv", "baseline", "cv", "none", 0, 0.0, val_ade_m=500, ade_m=400)
    add_run(con, "b-ctra", "baseline", "ctra", "none", 0, 0.0, val_ade_m=600, ade_m=300)
    add_run(con, "b-stat", "baseline", "stationary", "none", 0, 0.0, val_ade_m=2000, ade_m=1900)
    add_run(con, "m0", "model", "lstm", "residual", 0, 0.0, val_ade_m=450, ade_m=320)
    add_run(con, "m0b", "model", "lstm", "residual", 0, 0.0, val_ade_m=470, ade_m=360, seed=1)
    add_run(con, "m1a", "model", "lstm", "residual", 1, 0.01, val_ade_m=440, ade_m=380)
    add_run(con, "m1b", "model", "lstm", "residual", 1, 0.1, val_ade_m=460, ade_m=100)
    add_run(con, "old", "model", "lstm", "residual", 1, 1.0, val_ade_m=1, ade_m=1)
    con.execute("delete from evaluated_runs where run_id = 'old'")  # another grid's run
    for stem in ("fct_selected_runs", "fct_best_baselines", "fct_results"):
        warehouse.build(con, stem, {})
    build_choice(con)  # no validation vessels recorded: the lowest validation ADE is the verdict
    return con


def test_lambda_is_chosen_on_validation_among_the_evaluated_runs_only(results):
    chosen = results.execute(
        "select physics_order, lam, seeds from fct_selected_runs where kind = 'model' order by 1"
    ).fetchall()
    assert chosen == [(0, 0.0, 2), (1, 0.01, 1)]  # λ 0.1 has the better test ADE: not chosen


def test_the_best_baseline_is_chosen_on_validation_and_skill_is_against_it(results):
    assert results.execute("select horizon, baseline from fct_best_baselines").fetchall() == [
        (15, "cv")
    ]
    rows = results.execute(
        'select kind, architecture, physics_order, "case", ade_m, best_baseline_ade_m, '
        "round(skill_pct, 6), ade_reduction_pct from fct_results order by all"
    ).fetchall()
    by_key = {(r[1], r[2], r[3]): r for r in rows}
    assert by_key["lstm", 0, "case1"][4:7] == (340.0, 400.0, 15.0)  # mean over the two seeds
    assert by_key["lstm", 1, "case1"][4:7] == (380.0, 400.0, 5.0)
    assert by_key["lstm", 1, "case2"][5] == 600.0  # the best baseline's own case 2 ADE
    assert by_key["ctra", 0, "case1"][6] == 25.0  # baselines get a skill too
    assert by_key["stationary", 0, "case1"][6] == round(100 * (1 - 1900 / 400), 6)
    assert by_key["lstm", 1, "case1"][7] == pytest.approx(100 * (340 - 380) / 340)
    assert by_key["cv", 0, "case1"][7] is None  # no "ADE reduction" for baselines


def test_the_verdict_names_the_model_chosen_on_validation_and_warns_when_none_beats_the_baseline(
    results,
):
    from tasks.report.verdict import verdicts

    (verdict,) = verdicts(results, 120.0)
    assert (
        "lstm basic with residual targets and first-order physics loss (λ 0.01)"
        in (verdict["sentence"])
    )
    assert (
        "ADE 380 m, FDE 760 m" in verdict["sentence"] and "skill of +5.0 %" in verdict["sentence"]
    )
    assert "constant-velocity dead reckoning, scores ADE 400 m" in verdict["sentence"]
    assert verdict["warning"] is None
    results.execute("update fct_metrics set ade_m = ade_m + 1000 where run_id like 'm%'")
    warehouse.build(results, "fct_results", {})
    (worse,) = verdicts(results, 120.0)
    assert worse["warning"].startswith("No model beats the best baseline 30 minutes ahead")
