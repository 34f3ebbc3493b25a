"""Training on the NY Harbor windows: determinism, λ = 0, files, and that training learns."""

import polars as pl
import pytest
import torch

from models import architectures
from tasks.config import TrainConfig
from tasks.train.run_data import epoch_order
from tasks.train.specs import RunSpec
from tasks.train.train import train_one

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
    from tasks.dataset.regions import load_regions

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


@pytest.mark.parametrize("name", architectures())
def test_two_epochs_lower_the_training_loss(ny_windows, tmp_path, name):
    config = TrainConfig(epochs=2, max_train_windows=2000, max_validation_windows=300, patience=5)
    train_one(RunSpec(name, "basic", 1, 0.01, 10, seed=0), ny_windows, config, tmp_path / name)
    losses = pl.read_parquet(tmp_path / name / "history.parquet")["train_data_loss"].to_list()
    assert losses[1] < losses[0]


def test_a_horizon_without_windows_fails_clearly(ny_windows, tmp_path):
    with pytest.raises(ValueError, match="no train windows of horizon 7"):
        train_one(RunSpec("lstm", "basic", 0, 0.0, 7, seed=0), ny_windows, SMALL, tmp_path / "x")


def test_epoch_draws_are_fresh_seeded_and_cover_the_pool():
    generator = torch.Generator().manual_seed(5)
    draws = [epoch_order(1000, 100, generator) for _ in range(30)]
    again = torch.Generator().manual_seed(5)
    assert all(torch.equal(d, epoch_order(1000, 100, again)) for d in draws)
    assert all(len(d) == len(set(d.tolist())) == 100 for d in draws)  # without replacement
    assert not torch.equal(draws[0], draws[1])  # a fresh draw each epoch
    assert len(set(torch.cat(draws).tolist())) > 900  # 30 epochs see nearly the whole pool
    whole, plain = (torch.Generator().manual_seed(5) for _ in range(2))
    assert torch.equal(epoch_order(1000, None, whole), torch.randperm(1000, generator=plain))


def test_sampled_epochs_train_on_the_draw_and_validate_on_a_fixed_sample(ny_windows, tmp_path):
    sampled = TrainConfig(epochs=2, max_train_windows=1500, epoch_windows=300, patience=5)
    spec = RunSpec("lstm", "basic", 0, 0.0, 10, seed=2)
    first = train_one(spec, ny_windows, sampled, tmp_path / "a")
    second = train_one(spec, ny_windows, sampled, tmp_path / "b")
    whole = train_one(spec, ny_windows, SMALL, tmp_path / "c")
    assert (first.val_loss, first.val_ade_m) == (second.val_loss, second.val_ade_m)
    assert first.val_loss != whole.val_loss
    assert sampled.validation_limit() == 300
    assert "epoch_windows" not in SMALL.result_settings()  # unset: run ids stay as they were
    assert sampled.result_settings()["epoch_windows"] == 300
