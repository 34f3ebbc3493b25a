"""`[train] device`: auto picks what torch sees, and a GPU run matches the CPU run."""

import polars as pl
import pytest
import torch

from tasks.config import TrainConfig
from tasks.runs.objective import training_device
from tasks.runs.spec import RunSpec
from tasks.train.train import train_one

pytestmark = pytest.mark.slow  # trains models

SMALL = TrainConfig(epochs=2, max_train_windows=1500, max_validation_windows=500, patience=5)
CUDA = torch.cuda.is_available()


def test_auto_is_the_device_torch_sees():
    assert training_device("auto") == ("cuda" if CUDA else "cpu")
    assert training_device("cpu") == "cpu"


@pytest.mark.skipif(CUDA, reason="a GPU is present: cuda is valid here")
def test_cuda_without_a_gpu_is_one_clear_error():
    with pytest.raises(RuntimeError, match='train.device = "cuda", but torch sees no GPU'):
        training_device("cuda")


def test_device_changes_no_run_id_setting():
    assert TrainConfig(device="auto").result_settings() == TrainConfig().result_settings()


@pytest.mark.skipif(not CUDA, reason="needs a CUDA GPU")
@pytest.mark.parametrize("name", ["lstm", "transformer"])
def test_a_gpu_run_predicts_what_the_cpu_run_predicts(ny_windows, tmp_path, name):
    spec = RunSpec(name, "basic", 1, 0.1, 10, seed=0, target="offset")
    cpu = train_one(spec, ny_windows, SMALL, tmp_path / "cpu")
    gpu = train_one(spec, ny_windows, SMALL.model_copy(update={"device": "cuda"}), tmp_path / "gpu")
    assert gpu.val_ade_m == pytest.approx(
        cpu.val_ade_m, rel=1e-2
    )  # float32 sums in another order: a tolerance, not bits
    a, b = (pl.read_parquet(tmp_path / n / "predictions.parquet") for n in ("cpu", "gpu"))
    for column in ("lat", "lon"):  # degrees: 1e-3 is ~100 m, 1e-4 ~10 m
        assert (a[column] - b[column]).abs().max() < 1e-3
        assert (a[column] - b[column]).abs().median() < 1e-4
