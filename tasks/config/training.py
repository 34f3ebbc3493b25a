"""The config sections of training, evaluation, reporting and resources."""

import re
from typing import Any, Literal

from pydantic import Field, field_validator

from tasks.config.data import Section


class PhysicsConfig(Section):
    """DESIGN.md §5: the earth model of first order, and how kinematics evolve over the horizon."""

    earth: Literal["small_angle", "great_circle"] = "small_angle"
    kinematics: Literal["hold", "propagate"] = "hold"


class TrainConfig(Section):
    """DESIGN.md §6: Adam, batch 32, early stopping and ReduceLROnPlateau on validation loss."""

    epochs: int = Field(50, ge=1)
    batch_size: int = Field(32, ge=1)
    learning_rate: float = Field(1e-3, gt=0.0)
    patience: int = Field(5, ge=1)
    lr_patience: int = Field(2, ge=0)
    lr_factor: float = Field(0.5, gt=0.0, lt=1.0)
    loss: Literal["mse", "distance"] = "distance"
    grad_clip_norm: float = Field(1.0, ge=0.0)  # 0 turns clipping off
    max_train_windows: int | None = Field(None, ge=1)
    max_validation_windows: int | None = Field(None, ge=1)
    epoch_windows: int | None = Field(None, ge=1)  # a fresh seeded draw of the pool each epoch
    device: Literal["cpu", "cuda", "auto"] = "cpu"  # auto: cuda where torch sees a GPU
    threads: int = Field(1, ge=1)
    # "gaussian": a mean and a course-frame covariance per step, trained by its likelihood
    output: Literal["point", "gaussian"] = "point"
    # a Gaussian's mean learns by `loss` (its covariance by the likelihood), or all by likelihood
    gaussian_mean: Literal["data_loss", "likelihood"] = "data_loss"

    def result_settings(self) -> dict[str, Any]:
        """The settings that change a trained model (device and threads change only its speed)."""
        unset = {"epoch_windows"} if self.epoch_windows is None else set()  # ids stay as before
        unset |= {"output", "gaussian_mean"} if self.output == "point" else set()
        return self.model_dump(mode="json", exclude={"device", "threads"} | unset)

    def validation_limit(self) -> int | None:
        """The fixed seeded validation sample: `max_validation_windows`, else `epoch_windows`."""
        return self.max_validation_windows or self.epoch_windows


class EncodingConfig(Section):
    """How the `offset` and `residual` targets present a window to the model."""

    frame: Literal["north_east", "course"] = "course"
    step_inputs: bool = True
    position_inputs: bool = True


class GridConfig(Section):
    """DESIGN.md §6: the training grid; λ applies to physics orders 1 and 2 only."""

    architectures: list[str] = Field(
        ["lstm", "gru", "cnn", "convlstm", "tcn", "transformer"], min_length=1
    )
    sizes: list[Literal["basic", "complex"]] = Field(["basic", "complex"], min_length=1)
    orders: list[Literal[0, 1, 2]] = Field([0, 1, 2], min_length=1)
    targets: list[Literal["absolute", "offset", "residual"]] = Field(["residual"], min_length=1)
    lambdas: list[float] = Field([1e-4, 1e-3, 1e-2, 1e-1, 1.0], min_length=1)
    horizons: list[int] = Field([5, 10, 15], min_length=1)
    seeds: list[int] = Field([0], min_length=1)
    # "lanes": relative-target models read the traffic prior and the ship-type group too
    contexts: list[Literal["none", "lanes"]] = Field(["none"], min_length=1)
    # true: one model per grid point at the longest horizon, scored at every horizon above
    shared_horizons: bool = False
    # true: with two or more seeds, each grid point's seeds' models averaged too (kind "ensemble")
    seed_ensembles: bool = True

    @field_validator(
        "architectures", "sizes", "orders", "targets", "lambdas", "horizons", "seeds", "contexts"
    )
    @classmethod
    def _distinct(cls, values: list) -> list:
        repeated = sorted({str(v) for v in values if values.count(v) > 1})
        if repeated:
            raise ValueError(f"each value once: {', '.join(repeated)} repeated")
        return values

    @field_validator("architectures")
    @classmethod
    def _registered(cls, names: list[str]) -> list[str]:
        from models import ARCHITECTURE_NAMES  # not the registry: it would import torch

        unknown = [n for n in names if n not in ARCHITECTURE_NAMES]
        if unknown:
            raise ValueError(
                f"unknown architectures {unknown}; known: {', '.join(ARCHITECTURE_NAMES)}"
            )
        return names

    @field_validator("lambdas")
    @classmethod
    def _positive(cls, lambdas: list[float]) -> list[float]:
        if any(lam <= 0 for lam in lambdas):
            raise ValueError("every λ must be > 0 (order 0 is the run without physics)")
        return lambdas


class ReportConfig(Section):
    """What the HTML report shows; changes here never retrain or re-prepare anything."""

    track_windows: int = Field(4, ge=0, le=24)
    headline_rows: int = Field(12, ge=1)
    map_points: int = Field(15000, ge=100, le=200_000)  # the track map's points, in all
    prior_cells: int = Field(4000, ge=10, le=100_000)  # the traffic prior map's busiest cells


class ExecutorConfig(Section):
    """Where the grid and trip points run: local worker processes, or a Dask cluster."""

    kind: Literal["process", "dask"] = "process"
    workers: int = Field(2, ge=1)
    address: str | None = None
    prepare_buckets: int = Field(8, ge=1)  # trip points are built in this many vessel buckets
    # fewer points than this to interpolate: a "process" executor builds the buckets on threads
    # of the flow's process, as starting its worker processes (~5 s) costs more than they save
    pool_min_points: int = Field(8_000_000, ge=0)


MIN_MEMORY_BYTES = 100e6
MEMORY_UNITS = {"KB": 1e3, "MB": 1e6, "GB": 1e9, "TB": 1e12}
MEMORY_UNITS |= {"KiB": 2.0**10, "MiB": 2.0**20, "GiB": 2.0**30, "TiB": 2.0**40}


class WarehouseConfig(Section):
    """DuckDB resources: big sorts spill to `<data-dir>/tmp` beyond the memory limit."""

    memory_limit: str = Field("2GB", pattern=r"^\d+(\.\d+)?\s*(KB|MB|GB|TB|KiB|MiB|GiB|TiB)$")
    threads: int | None = Field(None, ge=1)

    @field_validator("memory_limit")
    @classmethod
    def _enough(cls, limit: str) -> str:
        number, unit = re.fullmatch(r"([\d.]+)\s*(\w+)", limit).groups()
        if float(number) * MEMORY_UNITS[unit] < MIN_MEMORY_BYTES:
            raise ValueError(f"{limit!r} is below 100 MB, too little for DuckDB's sorts")
        return limit


class QualityConfig(Section):
    """Data-quality gates: how many rows GX sees before it validates a sample instead."""

    max_rows: int = Field(500_000, ge=1_000)
    seed: int = 0
