"""The whole config tree and its loading: one TOML file, validated once, errors by dotted key."""

import tomllib
from pathlib import Path

from pydantic import PrivateAttr, ValidationError, field_validator, model_validator

from tasks.config.data import (
    CleanConfig,
    IngestConfig,
    InterpolateConfig,
    PriorConfig,
    Section,
    SegmentsConfig,
    SourceMapping,
    SplitConfig,
    WindowsConfig,
)
from tasks.config.training import (
    EncodingConfig,
    ExecutorConfig,
    GridConfig,
    PhysicsConfig,
    QualityConfig,
    ReportConfig,
    TrainConfig,
    WarehouseConfig,
)
from tasks.repo import REPO_ROOT

CONFIG_DIR = REPO_ROOT / "flows" / "configs"
# The names of the sources `tasks.ingest.sources` defines (it checks the two agree at import).
BUILTIN_SOURCE_NAMES = ("noaa", "dma", "tracktable", "parquet")


class ConfigError(ValueError):
    """A configuration file that cannot be read or does not validate."""


class Config(Section):
    """The whole configuration tree."""

    ingest: IngestConfig = IngestConfig()
    clean: CleanConfig = CleanConfig()
    interpolate: InterpolateConfig = InterpolateConfig()
    segments: SegmentsConfig = SegmentsConfig()
    split: SplitConfig = SplitConfig()
    windows: WindowsConfig = WindowsConfig()
    prior: PriorConfig = PriorConfig()
    physics: PhysicsConfig = PhysicsConfig()
    train: TrainConfig = TrainConfig()
    encoding: EncodingConfig = EncodingConfig()
    grid: GridConfig = GridConfig()
    executor: ExecutorConfig = ExecutorConfig()
    report: ReportConfig = ReportConfig()
    quality: QualityConfig = QualityConfig()
    warehouse: WarehouseConfig = WarehouseConfig()
    sources: dict[str, SourceMapping] = {}
    _source_text: str = PrivateAttr("(defaults)")

    @property
    def source_text(self) -> str:
        """The TOML text this config was loaded from, as the report shows it."""
        return self._source_text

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
    def _gaussian_relative_targets(self) -> "Config":
        if self.train.output == "gaussian" and "absolute" in self.grid.targets:
            raise ValueError(
                'train.output = "gaussian" needs metric targets: grid.targets has "absolute" '
                '(use "offset" or "residual", or train.output = "point")'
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


MAX_CONFIG_BYTES = 1 << 20  # a config is a few kB; more is not a config


def _read_text(path: Path) -> str:
    """The file's text: a regular file of at most MAX_CONFIG_BYTES, UTF-8, a BOM allowed."""
    try:
        if not path.exists():
            raise ConfigError(f"{path}: config file not found")
        if not path.is_file():  # a folder, a fifo, a device: never read (a fifo would hang)
            raise ConfigError(f"{path}: not a regular file; a config is a TOML file")
        with path.open("rb") as fh:
            data = fh.read(MAX_CONFIG_BYTES + 1)
    except OSError as exc:  # no permission, a name too long
        raise ConfigError(f"{path}: cannot read the config: {exc.strerror or exc}") from exc
    if len(data) > MAX_CONFIG_BYTES:
        raise ConfigError(f"{path}: larger than {MAX_CONFIG_BYTES >> 20} MB; not a config")
    try:
        return data.decode("utf-8").removeprefix("\ufeff")  # some editors write a BOM
    except UnicodeDecodeError as exc:
        raise ConfigError(f"{path}: not UTF-8 text (byte {exc.start}): a TOML file is") from exc


def load_config(path: Path | str | None = None) -> Config:
    """Load and validate a TOML config; errors name the file and each bad key's dotted name."""
    path = Path(path) if path else CONFIG_DIR / "default.toml"
    text = _read_text(path)
    try:
        raw = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"{path}: not valid TOML: {exc}") from exc
    except RecursionError as exc:
        raise ConfigError(f"{path}: tables or arrays nested too deeply to be a config") from exc
    try:
        config = Config.model_validate(raw)
    except ValidationError as exc:
        raise ConfigError(f"{path}: invalid configuration\n{_describe(exc)}") from exc
    except RecursionError as exc:
        raise ConfigError(f"{path}: tables or arrays nested too deeply to be a config") from exc
    config._source_text = text
    return config
