"""`[grid] seed_ensembles`: each grid point's seeds' models averaged, scored and compared as a run."""

import polars as pl
import pytest

from flows.train_grid import train_flow
from tasks.config import load_config
from tasks.paths import DataDir
from tests.flows.smoke import predict_next_day, query, train_edited_sample

pytestmark = pytest.mark.slow  # trains models

GRID = {"architectures": ["lstm"], "targets": ["residual"], "orders": [0, 1], "lambdas": [0.1]}
SEEDS = {"windows": {"horizons": [5]}, "grid": GRID | {"horizons": [5], "seeds": [0, 1]}}


@pytest.fixture(scope="module")
def averaged(tmp_path_factory):
    """The bundled sample's grid trained with two seeds, and their ensembles."""
    folder = tmp_path_factory.mktemp("ensembles")
    return folder, *train_edited_sample(folder, "ensembles", SEEDS)


def test_each_grid_point_has_one_ensemble_of_its_seeds(averaged):
    folder, _, outcome = averaged
    rows = query(
        folder / "data",
        "select physics_order, seeds, epochs, status from runs where kind = 'ensemble' "
        "order by physics_order",
    )
    assert rows == [(0, [0, 1], 0, "completed"), (1, [0, 1], 0, "completed")]
    assert outcome["runs"] == 6 and outcome["trained"] == 6  # 4 models, then 2 ensembles
    trained = query(folder / "data", "select count(distinct run_id) from run_epochs")
    assert trained == [(4,)]  # an ensemble trains nothing


def test_an_ensemble_predicts_the_mean_of_its_seeds(averaged):
    folder, _, _ = averaged
    data = DataDir(folder / "data")
    groups = query(
        data.root,
        "select e.run_id, list(m.run_id order by m.seed) from runs as e join runs as m "
        "on m.kind = 'model' and m.physics_order = e.physics_order where e.kind = 'ensemble' "
        "group by e.run_id",
    )
    assert len(groups) == 2
    for ensemble, members in groups:
        frames = [pl.read_parquet(data.run(r) / "predictions.parquet") for r in members]
        mean = pl.concat(frames).group_by("window_id", "step").agg(pl.col("lat", "lon").mean())
        ours = pl.read_parquet(data.run(ensemble) / "predictions.parquet")
        joined = ours.join(mean, on=["window_id", "step"], suffix="_mean")
        assert joined.height == ours.height == frames[0].height > 0
        assert (joined["lat"] - joined["lat_mean"]).abs().max() < 1e-6  # ~0.1 m
        assert (joined["lon"] - joined["lon_mean"]).abs().max() < 1e-6
        differ = frames[0].join(frames[1], on=["window_id", "step"], suffix="_1")
        assert (differ["lat"] - differ["lat_1"]).abs().max() > 1e-5  # the seeds do differ


def test_ensembles_are_scored_compared_and_chosen_like_models(averaged):
    folder, _, _ = averaged
    data = folder / "data"
    results = query(data, "select kind, seeds, members from fct_results where \"case\" = 'case1'")
    assert ("ensemble", 1, 2) in results and ("model", 2, None) in results
    compared = query(
        data,
        "select treatment, control, vessels from fct_comparisons "
        "where comparison = 'ensemble' and metric = 'ade' and \"case\" = 'case1'",
    )
    assert sorted(c[:2] for c in compared) == [
        ("first order, seed mean", "first order"),
        ("no physics, seed mean", "no physics"),
    ]
    assert all(c[2] > 0 for c in compared)
    baseline = query(
        data,
        "select count(*) from fct_comparisons where comparison = 'baseline' "
        "and treatment like '%seed mean'",
    )
    assert baseline[0][0] > 0


def test_a_rerun_trains_nothing_and_the_ensemble_predicts(averaged, tmp_path):
    folder, _, _ = averaged
    again = train_flow(load_config(folder / "ensembles.toml"), folder / "data")
    assert again["trained"] == 0
    (run_id,) = query(
        folder / "data", "select run_id from runs where kind = 'ensemble' order by run_id limit 1"
    )[0]
    out = tmp_path / "next.parquet"
    result = predict_next_day(folder, "ensembles", run_id, out)
    assert result.exit_code == 0, result.output
    predicted = pl.read_parquet(out).filter(pl.col("status") == "predicted")
    assert predicted.height > 0 and predicted["lat"].is_finite().all()
