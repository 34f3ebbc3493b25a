"""The lanes context model starts as the lanes baseline, and keeps it unless training beats it."""

from dataclasses import replace
from pathlib import Path

import numpy as np
import polars as pl
import pytest
import torch

from models.gaussian import forecast
from tasks.config import TrainConfig
from tasks.dataset.traffic_prior import lanes_forecast
from tasks.dataset.window_dataset import WindowDataset
from tasks.runs.folder import RunFolder
from tasks.runs.forecasts import new_model
from tasks.runs.run_data import encoding_for
from tasks.runs.spec import RunSpec
from tasks.train.train import train_one

pytestmark = pytest.mark.slow  # trains models

LANES = RunSpec("lstm", "basic", 0, 0.0, 10, 0, target="residual", frame="course", context="lanes")
LANES = replace(LANES, step_inputs=True, position_inputs=True, residual_over="lanes")


def _test_windows(ny_windows, rows: int = 400) -> tuple[torch.Tensor, np.ndarray, np.ndarray]:
    encoding = encoding_for(ny_windows, LANES)
    data = WindowDataset(Path(ny_windows.folder), "test", 10, ny_windows.input_steps)
    picked = np.arange(min(len(data), rows))
    x, _, state = data.batch(picked, encoding)
    return x, state.numpy(), data.window_ids(picked)


def test_an_untrained_lanes_model_forecasts_exactly_the_lanes_baseline(ny_windows):
    encoding = encoding_for(ny_windows, LANES)
    model = new_model(LANES, encoding).eval()
    x, state, _ = _test_windows(ny_windows)
    with torch.no_grad():
        mean, _ = forecast(model(x), encoding.gain)  # (B, H, 2) loss units
    ours = encoding.to_latlon(mean.numpy(), state)
    lanes = lanes_forecast(encoding.prior, state, 10, ny_windows.step_s)
    assert np.abs(lanes - ours).max() < 1e-5  # degrees: under a metre
    cv = encoding.to_latlon(np.zeros_like(mean.numpy()), state)
    assert np.abs(lanes - cv).max() > 1e-4  # the prior moves these forecasts off CV
    before = new_model(replace(LANES, residual_over="cv"), encoding).eval()  # a run from before
    with torch.no_grad():
        assert not before(x).abs().max()  # its zero head is constant velocity, as it was trained


def test_a_run_no_epoch_improves_on_validation_is_its_start(ny_windows, tmp_path):
    wild = TrainConfig(epochs=2, learning_rate=50.0, max_train_windows=1500, patience=5)
    result = train_one(LANES, ny_windows, wild, tmp_path / "run")
    assert result.best_epoch == 0 and result.epochs == 2  # both epochs were worse than the start
    run = RunFolder(tmp_path / "run")
    assert (run.history()["val_ade_m"] > result.val_ade_m).all()
    predicted = run.predictions().filter(pl.col("step") == 10)
    _, state, ids = _test_windows(ny_windows, rows=10**9)
    lanes = lanes_forecast(encoding_for(ny_windows, LANES).prior, state, 10, ny_windows.step_s)
    order = np.argsort(ids)
    kept = predicted.sort("window_id").select("lat", "lon").to_numpy()
    assert np.abs(kept - lanes[order, -1]).max() < 1e-5
