"""`[grid] contexts = ["none", "lanes"]`: models that read the traffic prior, compared with those
that do not; the lanes baseline and the strata mart on the same windows."""

from dataclasses import replace
from pathlib import Path

import numpy as np
import polars as pl
import pytest
import torch

from models.geodesy import haversine_m
from tasks.dataset.relative import cv_positions_deg
from tasks.dataset.window_dataset import WindowDataset
from tasks.paths import DataDir
from tasks.runs.forecasts import new_model
from tasks.runs.run_data import encoding_for
from tasks.runs.spec import PreparedWindows, RunSpec
from tasks.ship_types import SHIP_GROUPS
from tests.flows.smoke import predict_next_day, query, train_edited_sample

pytestmark = pytest.mark.slow  # trains models

GRID = {"architectures": ["lstm"], "targets": ["residual"], "orders": [0, 1], "lambdas": [0.1]}
LANES = {
    "windows": {"horizons": [5]},
    "grid": GRID | {"horizons": [5], "contexts": ["none", "lanes"]},
}


@pytest.fixture(scope="module")
def lanes(tmp_path_factory):
    """The bundled sample prepared with its traffic prior, the grid trained with both contexts."""
    folder = tmp_path_factory.mktemp("lanes")
    return folder, *train_edited_sample(folder, "lanes", LANES)


def test_each_context_is_its_own_run_result_and_comparison(lanes):
    folder, _, outcome = lanes
    data = folder / "data"
    runs = query(data, "select context, count(*) from runs where kind = 'model' group by 1")
    assert sorted(runs) == [("lanes", 2), ("none", 2)] and outcome["trained"] == 4
    ids = query(data, "select run_id from runs where context = 'lanes'")
    assert all("-residual-lanes-" in run_id for (run_id,) in ids)
    results = query(
        data, "select context, count(*) from fct_results where kind = 'model' group by 1"
    )
    assert sorted(results) == [("lanes", 4), ("none", 4)]  # 2 orders × 2 cases each
    compared = query(
        data,
        "select treatment, control from fct_comparisons where comparison = 'context' "
        "and \"case\" = 'case1' and metric = 'ade' order by 1",
    )
    assert compared == [
        ("first order, context lanes", "first order, context none"),
        ("no physics, context lanes", "no physics, context none"),
    ]
    physics = query(
        data,
        "select count(*) from fct_comparisons where comparison = 'physics' and context = 'lanes'",
    )
    assert physics[0][0] > 0  # physics is still compared among the models that read the lanes


def test_the_lanes_baseline_is_scored_and_the_strata_cover_every_test_window(lanes):
    folder, _, outcome = lanes
    data = folder / "data"
    baselines = query(data, "select architecture from runs where kind = 'baseline' order by 1")
    assert baselines == [("ctra",), ("cv",), ("lanes",), ("stationary",)]
    test_windows = query(
        data, "select count(*) from fct_windows where split = 'test' and horizon_steps = 5"
    )[0][0]
    sums = query(
        data,
        "select run_id, dimension, sum(windows) from fct_strata group by all "
        "having sum(windows) <> $n",
        {"n": test_windows},
    )
    assert sums == []
    oracle = query(
        data,
        "select o.ade_m, min(b.ade_m) from fct_strata as o join fct_strata as b "
        "using (dimension, stratum) where o.kind = 'oracle' and b.kind = 'baseline' "
        "and dimension = 'manoeuvre' group by o.run_id, o.stratum, o.ade_m",
    )
    assert oracle and all(best_of_each <= lowest + 1e-9 for best_of_each, lowest in oracle)
    by_stratum = query(
        data,
        "select dimension, count(distinct stratum), min(vessels) from fct_strata_comparisons "
        "group by 1 order by 1",
    )
    assert [row[0] for row in by_stratum] == ["manoeuvre", "ship_group"]
    assert all(strata >= 1 and vessels >= 1 for _, strata, vessels in by_stratum)


def test_an_untrained_lanes_model_is_constant_velocity_and_reads_the_prior(lanes):
    folder, _, outcome = lanes
    prepared = DataDir(folder / "data").prepared(outcome["data_version"])
    windows = PreparedWindows(str(prepared), 15, 120.0)
    spec = RunSpec("lstm", "basic", 0, 0.0, 5, 0, target="residual", frame="course")
    plain = encoding_for(windows, spec)
    lanes_spec = replace(spec, context="lanes")
    code = encoding_for(windows, lanes_spec)
    assert code.features == plain.features + 2 * 5 + 3 + len(SHIP_GROUPS)
    data = WindowDataset(Path(prepared), "test", 5, 15)
    rows = np.arange(min(len(data), 400))
    x, _, state = data.batch(rows, code)
    lanes_part = x[:, -1, plain.features : plain.features + 10]
    assert float(lanes_part.abs().max()) > 0  # the prior says something about these windows
    assert torch.equal(x[:, 0, plain.features :], x[:, -1, plain.features :])  # every step
    torch.manual_seed(0)
    model = new_model(lanes_spec, code)
    with torch.no_grad():
        pred = code.to_latlon(model(x).numpy() * code.gain, state.numpy())
    cv = cv_positions_deg(state.numpy(), 5, 120.0)
    assert haversine_m(pred[..., 0], pred[..., 1], cv[..., 0], cv[..., 1]).max() < 1e-3


@pytest.mark.parametrize("kind", ["model", "baseline"])
def test_predict_with_a_lanes_run(lanes, tmp_path, kind):
    folder, _, _ = lanes
    data = folder / "data"
    which = {
        "model": "context = 'lanes' and physics_order = 0",
        "baseline": "kind = 'baseline' and architecture = 'lanes'",
    }
    [(run_id,)] = query(data, f"select run_id from runs where {which[kind]}")
    out = tmp_path / "next.parquet"
    result = predict_next_day(folder, "lanes", run_id, out)
    assert result.exit_code == 0, result.output
    predicted = pl.read_parquet(out).filter(pl.col("status") == "predicted")
    assert predicted.height > 0 and predicted["lat"].is_finite().all()
