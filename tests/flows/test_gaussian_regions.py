"""`[train] output = "gaussian"` end to end: its own regions, calibrated, scored, compared and
predicted, beside the baselines' error-shaped ones."""

import json

import polars as pl
import pytest

from tasks.paths import DataDir
from tests.flows.smoke import predict_next_day, query, train_edited_sample

pytestmark = pytest.mark.slow  # trains models

GAUSSIAN = {
    "windows": {"horizons": [5]},
    "train": {"output": "gaussian"},
    "grid": {
        "architectures": ["lstm"],
        "targets": ["residual"],
        "orders": [0, 1],
        "lambdas": [0.1],
        "horizons": [5],
    },
}


@pytest.fixture(scope="module")
def gaussian(tmp_path_factory):
    """The bundled sample with a Gaussian LSTM grid trained on it."""
    folder = tmp_path_factory.mktemp("gaussian")
    return folder, *train_edited_sample(folder, "gaussian", GAUSSIAN)


def test_gaussian_runs_carry_their_own_regions_and_baselines_an_error_shape(gaussian):
    folder, _, outcome = gaussian
    data = DataDir(folder / "data")
    runs = query(data.root, "select run_id, kind from runs order by kind, run_id")
    models = [r for r, kind in runs if kind == "model"]
    assert len(models) == outcome["trained"] == 2 and all("-h5-gaussian-" in r for r in models)
    for run_id, kind in runs:
        regions = json.loads((data.run(run_id) / "regions.json").read_text())
        assert (regions["shape"] is None) == (kind == "model")
        assert len(regions["r90"]) == 5 and all(r > 0 for r in regions["r50"])
    steps = query(data.root, "select count(distinct run_id), count(*) from fct_calibration")
    assert steps == [(len(runs), 5 * len(runs))]
    compared = query(
        data.root,
        "select metric, count(*) from fct_comparisons where comparison = 'baseline' "
        "and \"case\" = 'case1' group by 1 order by 1",
    )
    assert compared == [("ade", 2), ("area_90", 2), ("fde", 2), ("nll", 2)]


def test_predict_writes_each_vessels_own_gaussian_ellipse(gaussian, tmp_path):
    folder, _, _ = gaussian
    best = query(
        folder / "data", "select run_id from runs where kind = 'model' order by val_ade_m limit 1"
    )[0][0]
    result = predict_next_day(folder, "gaussian", best, tmp_path / "next.parquet")
    assert result.exit_code == 0, result.output
    predicted = pl.read_parquet(tmp_path / "next.parquet").filter(pl.col("status") == "predicted")
    last = predicted.filter(pl.col("step") == 5)
    ratio = last["ellipse90_major_m"] / last["ellipse90_minor_m"]
    assert last.height >= 2 and ratio.n_unique() > 1  # its own shape, not one per step
    assert (predicted["ellipse90_major_m"] > 0).all()
