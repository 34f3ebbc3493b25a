"""`[grid] shared_horizons`: one model per grid point at the longest horizon, scored at each."""

import polars as pl
import pytest

from flows.train_grid import train_flow
from tasks.config import load_config
from tasks.dataset.files import WINDOWS_FILE
from tasks.paths import DataDir
from tests.configs import edited_config
from tests.conftest import CONFIGS
from tests.flows.smoke import predict_next_day, query, train_edited_sample

pytestmark = pytest.mark.slow  # trains models

SMOKE = CONFIGS / "smoke.toml"
GRID = {"architectures": ["lstm"], "targets": ["residual"], "orders": [0, 1], "lambdas": [0.1]}
SHARED = {
    "windows": {"horizons": [3, 5]},
    "grid": GRID | {"horizons": [3, 5], "shared_horizons": True},
}


@pytest.fixture(scope="module")
def shared(tmp_path_factory):
    """The bundled sample prepared for horizons 3 and 5, its grid trained with shared models."""
    folder = tmp_path_factory.mktemp("shared")
    return folder, *train_edited_sample(folder, "shared", SHARED)


def test_one_model_per_grid_point_is_trained_and_scored_at_every_horizon(shared):
    folder, _, outcome = shared
    data = folder / "data"
    runs = query(data, "select horizon, trained_horizon, epochs from runs where kind = 'model'")
    assert sorted(runs) == [(3, 5, 2), (3, 5, 2), (5, None, 2), (5, None, 2)]
    trained = query(data, "select count(distinct run_id) from run_epochs")
    assert trained == [(2,)]  # only the horizon-5 models went through epochs
    assert outcome["trained"] == 4
    chosen = query(data, "select distinct horizon from fct_results where kind = 'model'")
    assert sorted(chosen) == [(3,), (5,)]


def test_a_scored_run_predicts_the_first_steps_of_its_model(shared):
    folder, _, outcome = shared
    data = DataDir(folder / "data")
    pairs = query(
        data.root,
        """
        select short.run_id, long.run_id from runs as short join runs as long
        on short.trained_horizon = long.horizon and short.physics_order = long.physics_order
        and short.seed = long.seed and long.trained_horizon is null and long.kind = 'model'
        """,
    )
    assert len(pairs) == 2
    windows = pl.read_parquet(data.prepared(outcome["data_version"]) / WINDOWS_FILE)
    same = windows.filter(pl.col("split") == "test").select(
        "window_id", "segment_id", "start_idx", "horizon_steps"
    )
    for short_id, long_id in pairs:
        short, long = (
            pl.read_parquet(data.run(run) / "predictions.parquet").join(same, on="window_id")
            for run in (short_id, long_id)
        )
        assert short["step"].max() == 3 and long["step"].max() == 5
        matched = short.join(long, on=["segment_id", "start_idx", "step"], suffix="_long")
        assert matched.height == long.filter(pl.col("step") <= 3).height > 0
        assert (matched["lat"] - matched["lat_long"]).abs().max() < 1e-6
        assert (matched["lon"] - matched["lon_long"]).abs().max() < 1e-6


def test_a_rerun_trains_nothing_and_per_horizon_models_are_other_runs(shared, tmp_path):
    folder, _, _ = shared
    data = folder / "data"
    again = train_flow(load_config(folder / "shared.toml"), data)
    assert again["trained"] == 0
    separate = SHARED | {"grid": SHARED["grid"] | {"shared_horizons": False}}
    config = edited_config(SMOKE, tmp_path / "separate.toml", separate)
    plan = train_flow(config, data, plan_only=True)["plan"]
    assert plan.endswith("4 runs, 0 done, 4 to train")  # a shared model's loss spans 3 and 5
    loss = query(data, "select distinct loss_horizons from runs where kind = 'model'")
    assert loss == [([3, 5],)]


def test_a_shared_models_loss_is_the_mean_of_each_horizons_loss():
    import torch

    from tasks.runs.objective import data_loss, step_weights

    weights = step_weights((5, 10, 15), 15)
    assert float(weights.sum()) == pytest.approx(1.0)
    assert weights[0] == pytest.approx((1 / 5 + 1 / 10 + 1 / 15) / 3)
    assert weights[14] == pytest.approx(1 / 15 / 3) and step_weights(None, 15) is None
    pred, y = torch.randn(4, 15, 2, dtype=torch.float64), torch.randn(4, 15, 2, dtype=torch.float64)
    each = [data_loss(pred[:, :h], y[:, :h], "distance") for h in (5, 10, 15)]
    assert data_loss(pred, y, "distance", weights.double()) == pytest.approx(sum(each) / 3)
    uniform = step_weights((15,), 15).double()
    assert data_loss(pred, y, "mse", uniform) == pytest.approx(data_loss(pred, y, "mse"))


def test_predict_with_a_scored_run_gives_its_horizon(shared, tmp_path):
    folder, _, _ = shared
    data = folder / "data"
    [(run_id,)] = query(
        data, "select run_id from runs where trained_horizon = 5 and physics_order = 0"
    )
    out = tmp_path / "next.parquet"
    result = predict_next_day(folder, "shared", run_id, out)
    assert result.exit_code == 0, result.output
    predicted = pl.read_parquet(out).filter(pl.col("status") == "predicted")
    assert predicted.height > 0
    assert predicted.group_by("mmsi").len()["len"].unique().to_list() == [3]
