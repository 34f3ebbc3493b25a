"""A run folder, `<data-dir>/runs/<run_id>/`: the one place its files are named and written."""

import json
import os
import shutil
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import polars as pl
import torch

from tasks import atomic
from tasks.paths import RUNS, DataDir
from tasks.runs.regions import Regions, load_regions

MODEL_FILE = "model.pt"  # the weights (a seed ensemble: every member's)
PREDICTIONS_FILE = "predictions.parquet"  # the test windows' predictions and regions
VALIDATION_VESSELS_FILE = "validation_vessels.parquet"  # each validation vessel's ADE
HISTORY_FILE = "history.parquet"  # a trained run's epochs
RESULT_FILE = "result.json"  # its spec, its result, and what it was scored from
ERROR_LOG = "error.log"  # a failed run's traceback and last progress lines


def runs_dir(data_dir: Path) -> Path:
    """Where run folders live: `<data-dir>/runs/`."""
    return DataDir(data_dir).runs


def predictions_relative(run_id: str) -> str:
    """A run's predictions relative to its data dir, as the `stg_predictions` view reads them."""
    return f"{RUNS}/{run_id}/{PREDICTIONS_FILE}"


@dataclass(frozen=True)
class StagedRun:
    """A run folder being written: nothing here is seen until the whole folder is in place."""

    path: Path

    def save_model(self, state: dict[str, torch.Tensor]) -> None:
        """Write the model's weights."""
        torch.save(state, self.path / MODEL_FILE)

    def share_model(self, source: "RunFolder") -> None:
        """The weights of `source` (the same model scored otherwise): a hard link, else a copy."""
        try:
            os.link(source.model_file, self.path / MODEL_FILE)
        except OSError:
            shutil.copyfile(source.model_file, self.path / MODEL_FILE)

    def write(
        self,
        predictions: pl.DataFrame,
        regions: Regions,
        validation_vessels: pl.DataFrame | None = None,
    ) -> None:
        """The test predictions, the regions calibrated on validation, and (a model) each
        validation vessel's windows and summed ADE."""
        predictions.write_parquet(self.path / PREDICTIONS_FILE)
        if validation_vessels is not None:
            validation_vessels.write_parquet(self.path / VALIDATION_VESSELS_FILE)
        regions.write(self.path)

    def write_history(self, history: list[dict[str, Any]]) -> None:
        """A trained run's epochs."""
        pl.DataFrame(history).write_parquet(self.path / HISTORY_FILE)

    def write_result(self, record: dict[str, Any]) -> None:
        """`result.json`: written last, with the rest already staged."""
        (self.path / RESULT_FILE).write_text(json.dumps(record, indent=1))


@dataclass(frozen=True)
class RunFolder:
    """One run's folder; it appears only complete (see `writing`)."""

    path: Path

    @classmethod
    def of(cls, data_dir: Path, run_id: str) -> "RunFolder":
        """The folder of `run_id` in `data_dir`."""
        return cls(runs_dir(data_dir) / run_id)

    @property
    def run_id(self) -> str:
        """The run id the folder is named by."""
        return self.path.name

    @property
    def model_file(self) -> Path:
        """The model's weights."""
        return self.path / MODEL_FILE

    def record(self) -> dict[str, Any] | None:
        """`result.json` whole (spec, result, source), or None when the run has not completed."""
        path = self.path / RESULT_FILE
        return json.loads(path.read_text()) if path.exists() else None

    def result(self) -> dict[str, Any] | None:
        """The result a completed run reports (epochs, seconds, validation ADE, …), else None."""
        record = self.record()
        return None if record is None else record["result"]

    def history(self) -> pl.DataFrame | None:
        """A trained run's epochs (None for a baseline, a rescored run or an ensemble)."""
        path = self.path / HISTORY_FILE
        return pl.read_parquet(path, glob=False) if path.exists() else None

    def predictions(self) -> pl.DataFrame:
        """The test windows' predictions."""
        return pl.read_parquet(self.path / PREDICTIONS_FILE, glob=False)

    def validation_vessels(self) -> pl.DataFrame | None:
        """Each validation vessel's windows and summed ADE (None for a baseline, or a run from
        before they were kept)."""
        path = self.path / VALIDATION_VESSELS_FILE
        return pl.read_parquet(path, glob=False) if path.exists() else None

    def regions(self) -> Regions | None:
        """The regions calibrated on validation, if the run has them."""
        return load_regions(self.path)

    def error_log(self) -> Path | None:
        """The `error.log` a failed attempt left, if any."""
        path = self.path / ERROR_LOG
        return path if path.is_file() else None

    @contextmanager
    def writing(self) -> Iterator[StagedRun]:
        """Stage the whole folder, then replace any earlier one at once (an old `error.log`
        goes with it); on an error nothing of it is left."""
        with atomic.replacing(self.path, folder=True) as staging:
            yield StagedRun(staging)


def validation_vessels_relative(run_id: str) -> str:
    """A run's validation vessels relative to its data dir (`stg_validation_vessels`)."""
    return f"{RUNS}/{run_id}/{VALIDATION_VESSELS_FILE}"


def sweep_partial_runs(data_dir: Path) -> int:
    """Delete half-written run folders left by a crash (one pipeline per data dir at a time)."""
    folder = runs_dir(data_dir)
    partial = list(folder.glob(".*")) if folder.exists() else []
    for staged in partial:
        shutil.rmtree(staged, ignore_errors=True)
    return len(partial)
