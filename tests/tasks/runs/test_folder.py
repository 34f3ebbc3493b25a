"""The run contract's folder: written whole or not at all, read back as written, and the only
writer of a run's files."""

import os

import polars as pl
import pytest
import torch

from tasks.runs.folder import RunFolder, predictions_relative, sweep_partial_runs
from tasks.runs.regions import Regions

PREDICTIONS = pl.DataFrame({"window_id": [1, 1], "step": [1, 2], "lat": [0.5, 0.6]})
VESSELS = pl.DataFrame({"mmsi": [7, 9], "windows": [3, 1], "ade_sum_m": [30.0, 12.5]})
REGIONS = Regions(r50=(1.0, 1.2), r90=(2.0, 2.5), shape=((1.0, 0.5, 0.1), (1.1, 0.6, 0.2)))


def _write(folder: RunFolder, history: list[dict] | None = None) -> None:
    with folder.writing() as staged:
        staged.save_model({"head.bias": torch.arange(4.0)})
        if history is not None:
            staged.write_history(history)
        staged.write(PREDICTIONS, REGIONS, VESSELS)
        staged.write_result({"spec": {"seed": 0}, "result": {"epochs": 2, "val_ade_m": 9.5}})


def test_a_written_run_reads_back_as_written(tmp_path):
    run = RunFolder.of(tmp_path, "lstm-x")
    assert run.path == tmp_path / "runs" / "lstm-x" and run.run_id == "lstm-x"
    assert run.result() is None and run.regions() is None and run.error_log() is None
    _write(run, history=[{"epoch": 1, "val_loss": 0.5}, {"epoch": 2, "val_loss": 0.4}])
    assert run.result() == {"epochs": 2, "val_ade_m": 9.5}
    assert run.record()["spec"] == {"seed": 0}
    assert run.predictions().equals(PREDICTIONS)
    assert run.validation_vessels().equals(VESSELS)
    assert run.regions() == REGIONS
    assert run.history()["val_loss"].to_list() == [0.5, 0.4]
    assert torch.equal(
        torch.load(run.model_file, weights_only=True)["head.bias"], torch.arange(4.0)
    )
    assert predictions_relative("lstm-x") == "runs/lstm-x/predictions.parquet"
    assert (tmp_path / predictions_relative("lstm-x")).exists()


def test_a_failed_write_leaves_nothing_and_keeps_the_earlier_folder(tmp_path):
    run = RunFolder.of(tmp_path, "lstm-x")
    _write(run)
    (run.path / "error.log").write_text("an earlier failure")
    with pytest.raises(RuntimeError, match="disk full"), run.writing() as staged:
        staged.write(PREDICTIONS, REGIONS)
        raise RuntimeError("disk full")
    assert run.result() == {"epochs": 2, "val_ade_m": 9.5}  # the earlier folder, untouched
    assert run.error_log() is not None
    assert sorted(p.name for p in (tmp_path / "runs").iterdir()) == ["lstm-x"]
    _write(run)  # a completed rewrite replaces the folder whole: the old evidence goes
    assert run.error_log() is None and run.history() is None


def test_a_rescored_run_shares_its_models_weights(tmp_path):
    trained, rescored = RunFolder.of(tmp_path, "h15"), RunFolder.of(tmp_path, "h5")
    _write(trained)
    with rescored.writing() as staged:
        staged.share_model(trained)
        staged.write(PREDICTIONS, REGIONS)
        staged.write_result({"result": {"epochs": 0}})
    assert os.path.samefile(trained.model_file, rescored.model_file)  # a hard link, one copy


def test_half_written_folders_from_a_crash_are_swept(tmp_path):
    run = RunFolder.of(tmp_path, "lstm-x")
    _write(run)
    (tmp_path / "runs" / ".lstm-y.tmp").mkdir()
    assert sweep_partial_runs(tmp_path) == 1
    assert sorted(p.name for p in (tmp_path / "runs").iterdir()) == ["lstm-x"]
