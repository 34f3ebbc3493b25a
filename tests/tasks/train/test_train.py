"""Training on the NY Harbor windows: determinism, λ = 0, files, and that training learns."""

import polars as pl
import pytest
import torch

from tasks.config import TrainConfig
from tasks.runs.spec import RunSpec
from tasks.train.train import train_one

pytestmark = pytest.mark.slow  # trains models

SMALL = TrainConfig(epochs=2, max_train_windows=1500, max_validation_windows=500, patience=5)


def weights(folder):
    return torch.load(folder / "model.pt", weights_only=True)


def test_same_seed_same_weights_other_seed_other_weights(ny_windows, tmp_path):
    spec = RunSpec("lstm", "basic", 1, 0.1, 10, seed=7)
    first = train_one(spec, ny_windows, SMALL, tmp_path / "a")
    second = train_one(spec, ny_windows, SMALL, tmp_path / "b")
    other = train_one(
        RunSpec("lstm", "basic", 1, 0.1, 10, seed=8), ny_windows, SMALL, tmp_path / "c"
    )
    a, b, c = (weights(tmp_path / n) for n in "abc")
    assert all(torch.equal(a[k], b[k]) for k in a)
    assert (first.val_ade_m, first.val_loss) == (second.val_ade_m, second.val_loss)
    assert not all(torch.equal(a[k], c[k]) for k in a)
    assert other.folder.endswith("c")


def test_lambda_zero_is_exactly_the_data_loss(ny_windows, tmp_path):
    train_one(RunSpec("gru", "basic", 0, 0.0, 10, seed=3), ny_windows, SMALL, tmp_path / "none")
    train_one(RunSpec("gru", "basic", 2, 0.0, 10, seed=3), ny_windows, SMALL, tmp_path / "heun0")
    a, b = weights(tmp_path / "none"), weights(tmp_path / "heun0")
    assert all(torch.equal(a[k], b[k]) for k in a)
    history = pl.read_parquet(tmp_path / "heun0" / "history.parquet")
    assert (history["train_physics_loss"] > 0).all()  # computed and recorded, weighted by 0


def test_run_folder_holds_model_history_and_every_test_prediction(ny_windows, tmp_path):
    out = tmp_path / "run"
    result = train_one(RunSpec("cnn", "basic", 1, 0.01, 10, seed=1), ny_windows, SMALL, out)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run"]  # no temporary folder left
    assert {p.name for p in out.iterdir()} == {
        "model.pt",
        "history.parquet",
        "predictions.parquet",
        "regions.json",
        "result.json",
        "validation_vessels.parquet",
    }
    history = pl.read_parquet(out / "history.parquet")
    assert history.columns == [
        "epoch",
        "train_data_loss",
        "train_physics_loss",
        "val_loss",
        "val_ade_m",
        "lr",
        "seconds",
    ]
    assert history.height == result.epochs == 2
    predictions = pl.read_parquet(out / "predictions.parquet")
    windows = pl.read_parquet(f"{ny_windows.folder}/windows.parquet").filter(
        (pl.col("split") == "test") & (pl.col("horizon_steps") == 10)
    )
    assert predictions.height == windows.height * 10
    assert set(predictions["window_id"]) == set(windows["window_id"])
    assert predictions["lat"].is_between(39.0, 42.0).all()
    regions = predictions.select("sd_along_m", "sd_across_m", "r50", "r90")
    assert (regions.to_numpy() > 0).all() and (predictions["r90"] > predictions["r50"]).all()


def test_a_gaussian_run_predicts_its_own_regions_calibrated_on_validation(ny_windows, tmp_path):
    from tasks.runs.regions import load_regions

    spec = RunSpec("lstm", "basic", 1, 0.01, 10, seed=2, target="residual", frame="course")
    gaussian = SMALL.model_copy(update={"output": "gaussian"})
    result = train_one(spec, ny_windows, gaussian, tmp_path / "gaussian")
    train_one(spec, ny_windows, SMALL, tmp_path / "point")
    assert weights(tmp_path / "gaussian")["head.bias"].numel() == 10 * 5
    history = pl.read_parquet(tmp_path / "gaussian" / "history.parquet")
    assert history["val_loss"].is_finite().all() and result.val_ade_m > 0
    predictions = pl.read_parquet(tmp_path / "gaussian" / "predictions.parquet")
    per_step = predictions.group_by("step").agg(pl.col("sd_along_m").n_unique()).sort("step")
    assert (per_step["sd_along_m"] > 100).all()  # the model's own, window by window
    regions, point = load_regions(tmp_path / "gaussian"), load_regions(tmp_path / "point")
    assert regions.shape is None and point.shape is not None  # a point run: its errors' shape
    assert all(0 < a < b < float("inf") for a, b in zip(regions.r50, regions.r90, strict=True))


def test_a_likelihood_trained_mean_is_another_model(ny_windows, tmp_path):
    from tasks.runs.objective import data_loss, gaussian_loss

    spec = RunSpec("gru", "basic", 0, 0.0, 10, seed=4, target="residual", frame="course")
    for mean in ("data_loss", "likelihood"):
        config = SMALL.model_copy(update={"output": "gaussian", "gaussian_mean": mean})
        train_one(spec, ny_windows, config, tmp_path / mean)
    a, b = weights(tmp_path / "data_loss"), weights(tmp_path / "likelihood")
    assert not all(torch.equal(a[k], b[k]) for k in a)
    pred, y = torch.zeros(4, 3, 2, requires_grad=True), torch.ones(4, 3, 2)
    chol = torch.tensor([1.0, 0.3, 2.0]).expand(4, 3, 3)
    config = SMALL.model_copy(update={"output": "gaussian", "loss": "distance"})
    likelihood = config.model_copy(update={"gaussian_mean": "likelihood"})
    (point,) = torch.autograd.grad(data_loss(pred, y, "distance"), pred)
    (decoupled,) = torch.autograd.grad(gaussian_loss(pred, chol, y, config), pred)
    (joint,) = torch.autograd.grad(gaussian_loss(pred, chol, y, likelihood), pred)
    assert torch.allclose(decoupled, point)  # the likelihood never reaches the mean
    assert not torch.allclose(joint, point)
