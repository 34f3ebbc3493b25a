"""The typed, frozen configuration tree, loaded from TOML; each stage takes only its section."""

import tomllib
from datetime import datetime
from pathlib import Path
from typing import Any, Literal

from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator, model_validator

from tasks.ship_types import SHIP_TYPE_CODES

CONFIG_DIR = Path(__file__).resolve().parents[1] / "flows" / "configs"
CANONICAL_INPUT_COLUMNS = ("mmsi", "ts", "lat", "lon", "sog", "cog", "heading", "ship_type")

# The names of the sources `tasks.ingest.sources` defines (it checks the two agree at import).
BUILTIN_SOURCE_NAMES = ("noaa", "dma", "tracktable", "parquet")


class ConfigError(ValueError):
    """A configuration file that cannot be read or does not validate."""


class _Section(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class SourceMapping(_Section):
    """A user-declared source: which column holds what, and how to read it."""

    format: Literal["csv", "parquet"] = "csv"
    columns: dict[Literal[CANONICAL_INPUT_COLUMNS], str]
    timestamp_format: str | None = None
    timezone: str = "UTC"
    sog_unit: Literal["knots", "mps", "kmh"] = "knots"
    ship_type_map: dict[str, int] = {}
    mmsi_is_real: bool = True
    delimiter: str = Field(",", min_length=1, max_length=1)

    @field_validator("columns")
    @classmethod
    def _has_positions(cls, columns: dict[str, str]) -> dict[str, str]:
        missing = [name for name in ("mmsi", "ts", "lat", "lon") if name not in columns]
        if missing:
            raise ValueError(f"missing required columns: {', '.join(missing)}")
        return columns


class IngestConfig(_Section):
    """How raw files become the canonical archive."""

    bundled_sample: bool = False
    max_unparseable_fraction: float = Field(0.01, ge=0.0, le=1.0)
    derive_max_gap_s: float = Field(3600.0, gt=0.0)


class Region(_Section):
    """A lon/lat bounding box in degrees."""

    lon_min: float = Field(ge=-180.0, le=180.0)
    lon_max: float = Field(ge=-180.0, le=180.0)
    lat_min: float = Field(ge=-90.0, le=90.0)
    lat_max: float = Field(ge=-90.0, le=90.0)

    @model_validator(mode="after")
    def _ordered(self) -> "Region":
        if self.lon_min >= self.lon_max or self.lat_min >= self.lat_max:
            raise ValueError("needs lon_min < lon_max and lat_min < lat_max")
        return self


class CleanConfig(_Section):
    """DESIGN.md §4 rules 1–8: the filters of the SQL stages."""

    region: Region | None = None
    time_start: datetime | None = None
    time_end: datetime | None = None
    ship_types: Literal["all"] | list[str | int] = ["cargo", "tanker"]
    validate_mmsi: bool = True
    min_sog_kn: float = Field(0.5, ge=0.0)
    max_sog_kn: float = Field(50.0, gt=0.0)
    require_kinematics: bool = True
    min_points: int = Field(300, ge=1)
    trip_gap_min: float = Field(60.0, gt=0.0)

    @field_validator("ship_types")
    @classmethod
    def _known_types(cls, value: str | list[str | int]) -> str | list[str | int]:
        if value == "all":
            return value
        unknown = [v for v in value if isinstance(v, str) and v not in SHIP_TYPE_CODES]
        if unknown:
            known = ", ".join(SHIP_TYPE_CODES)
            raise ValueError(f"unknown ship types {unknown}; known: all, {known} or AIS codes")
        if not value:
            raise ValueError('needs at least one ship type, or "all"')
        return value

    @model_validator(mode="after")
    def _time_ordered(self) -> "CleanConfig":
        if self.time_start and self.time_end and self.time_start >= self.time_end:
            raise ValueError("time_start must be before time_end")
        return self


class InterpolateConfig(_Section):
    """DESIGN.md §4 rule 9: every trip resampled onto a uniform time grid."""

    step_s: float = Field(120.0, gt=0.0)
    interpolation: Literal["pchip", "kinematic"] = "pchip"
    workers: int = Field(2, ge=1)


class SegmentsConfig(_Section):
    """Rules 10–11: which interpolated trips are kept, and what counts as plausible motion."""

    min_duration_h: float = Field(3.0, gt=0.0)
    max_accel_mps2: float = Field(0.5, gt=0.0)
    max_cog_rate_dps: float = Field(3.0, gt=0.0)
    plausible_fraction: float = Field(0.99, ge=0.0, le=1.0)


class SplitConfig(_Section):
    """Rule 12: vessels, not windows, go to test, then train/validation."""

    test_fraction: float = Field(0.10, gt=0.0, lt=1.0)
    validation_fraction: float = Field(0.20, gt=0.0, lt=1.0)
    seed: int = 42


class WindowsConfig(_Section):
    """Rule 14: sliding windows of `input_steps` in, each horizon out, stride 1."""

    input_steps: int = Field(15, ge=2)
    horizons: list[int] = Field([5, 10, 15], min_length=1)

    @field_validator("horizons")
    @classmethod
    def _positive_unique(cls, horizons: list[int]) -> list[int]:
        if any(h < 1 for h in horizons) or len(set(horizons)) != len(horizons):
            raise ValueError("horizons must be distinct whole numbers of steps ≥ 1")
        return sorted(horizons)


class PhysicsConfig(_Section):
    """DESIGN.md §5: the earth model of first order, and how kinematics evolve over the horizon."""

    earth: Literal["small_angle", "great_circle"] = "small_angle"
    kinematics: Literal["hold", "propagate"] = "hold"


class TrainConfig(_Section):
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
    device: Literal["cpu", "cuda"] = "cpu"
    threads: int = Field(1, ge=1)

    def result_settings(self) -> dict[str, Any]:
        """The settings that change a trained model (device and threads change only its speed)."""
        return self.model_dump(mode="json", exclude={"device", "threads"})


class EncodingConfig(_Section):
    """How the `offset` and `residual` targets present a window to the model."""

    frame: Literal["north_east", "course"] = "course"
    step_inputs: bool = True
    position_inputs: bool = True


class GridConfig(_Section):
    """DESIGN.md §6: the training grid; λ applies to physics orders 1 and 2 only."""

    architectures: list[str] = ["lstm", "gru", "cnn", "convlstm", "tcn", "transformer"]
    sizes: list[Literal["basic", "complex"]] = ["basic", "complex"]
    orders: list[Literal[0, 1, 2]] = [0, 1, 2]
    targets: list[Literal["absolute", "offset", "residual"]] = ["residual"]
    lambdas: list[float] = [1e-4, 1e-3, 1e-2, 1e-1, 1.0]
    horizons: list[int] = [5, 10, 15]
    seeds: list[int] = [0]

    @field_validator("architectures")
    @classmethod
    def _registered(cls, names: list[str]) -> list[str]:
        from models import architectures

        unknown = [n for n in names if n not in architectures()]
        if unknown:
            raise ValueError(
                f"unknown architectures {unknown}; known: {', '.join(architectures())}"
            )
        return names

    @field_validator("lambdas")
    @classmethod
    def _positive(cls, lambdas: list[float]) -> list[float]:
        if any(lam <= 0 for lam in lambdas):
            raise ValueError("every λ must be > 0 (order 0 is the run without physics)")
        return lambdas


class ReportConfig(_Section):
    """What the HTML report shows; changes here never retrain or re-prepare anything."""

    track_windows: int = Field(4, ge=0, le=24)
    headline_rows: int = Field(12, ge=1)
    map_points: int = Field(15000, ge=100, le=200_000)  # the track map's points, in all


class ExecutorConfig(_Section):
    """Where the grid runs: local worker processes, or a Dask cluster (local or at `address`)."""

    kind: Literal["process", "dask"] = "process"
    workers: int = Field(2, ge=1)
    address: str | None = None


class WarehouseConfig(_Section):
    """DuckDB resources: big sorts spill to `<data-dir>/tmp` beyond the memory limit."""

    memory_limit: str = Field("2GB", pattern=r"^\d+(\.\d+)?\s*(KB|MB|GB|TB|KiB|MiB|GiB|TiB)$")
    threads: int | None = Field(None, ge=1)


class QualityConfig(_Section):
    """Data-quality gates: how many rows GX sees before it validates a sample instead."""

    max_rows: int = Field(500_000, ge=1_000)
    seed: int = 0


class Config(_Section):
    """The whole configuration tree."""

    ingest: IngestConfig = IngestConfig()
    clean: CleanConfig = CleanConfig()
    interpolate: InterpolateConfig = InterpolateConfig()
    segments: SegmentsConfig = SegmentsConfig()
    split: SplitConfig = SplitConfig()
    windows: WindowsConfig = WindowsConfig()
    physics: PhysicsConfig = PhysicsConfig()
    train: TrainConfig = TrainConfig()
    encoding: EncodingConfig = EncodingConfig()
    grid: GridConfig = GridConfig()
    executor: ExecutorConfig = ExecutorConfig()
    report: ReportConfig = ReportConfig()
    quality: QualityConfig = QualityConfig()
    warehouse: WarehouseConfig = WarehouseConfig()
    sources: dict[str, SourceMapping] = {}

    @model_validator(mode="after")
    def _windows_fit_segments(self) -> "Config":
        steps = self.segments.min_duration_h * 3600.0 / self.interpolate.step_s
        longest = self.windows.input_steps + max(self.windows.horizons)
        if longest > steps:
            raise ValueError(
                f"windows.horizons: input_steps + horizon = {longest} steps is longer than the "
                f"shortest segment ({steps:g} steps of segments.min_duration_h)"
            )
        return self

    @model_validator(mode="after")
    def _horizons_prepared(self) -> "Config":
        missing = sorted(set(self.grid.horizons) - set(self.windows.horizons))
        if missing:
            raise ValueError(
                f"grid.horizons {missing} are not in windows.horizons {self.windows.horizons}"
            )
        return self

    @field_validator("sources")
    @classmethod
    def _no_builtin_names(cls, sources: dict[str, SourceMapping]) -> dict[str, SourceMapping]:
        clash = sorted(set(sources) & set(BUILTIN_SOURCE_NAMES))
        if clash:
            raise ValueError(f"{clash} are built-in source names; choose another name")
        return sources


def _describe(error: ValidationError) -> str:
    lines = []
    for item in error.errors():
        where = ".".join(str(part) for part in item["loc"] if not str(part).startswith("function"))
        lines.append(f"  {where or '(top level)'}: {item['msg']}")
    return "\n".join(lines)


def load_config(path: Path | str | None = None) -> Config:
    """Load and validate a TOML config; errors name the file and each bad key's dotted name."""
    path = Path(path) if path else CONFIG_DIR / "default.toml"
    try:
        raw = tomllib.loads(path.read_text())
    except FileNotFoundError as exc:
        raise ConfigError(f"{path}: config file not found") from exc
    except UnicodeDecodeError as exc:
        raise ConfigError(f"{path}: not UTF-8 text (byte {exc.start}): a TOML file is") from exc
    except OSError as exc:  # a directory, no permission
        raise ConfigError(f"{path}: cannot read the config: {exc.strerror or exc}") from exc
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"{path}: not valid TOML: {exc}") from exc
    try:
        return Config.model_validate(raw)
    except ValidationError as exc:
        raise ConfigError(f"{path}: invalid configuration\n{_describe(exc)}") from exc
