"""The typed, frozen configuration tree, loaded from TOML; each stage takes only its section."""

from tasks.config.data import (
    CANONICAL_INPUT_COLUMNS,
    CleanConfig,
    IngestConfig,
    InterpolateConfig,
    Region,
    Section,
    SegmentsConfig,
    SourceMapping,
    SplitConfig,
    WindowsConfig,
    utc_naive,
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
from tasks.config.tree import BUILTIN_SOURCE_NAMES, CONFIG_DIR, Config, ConfigError, load_config

__all__ = [
    "BUILTIN_SOURCE_NAMES",
    "CANONICAL_INPUT_COLUMNS",
    "CONFIG_DIR",
    "CleanConfig",
    "Config",
    "ConfigError",
    "EncodingConfig",
    "ExecutorConfig",
    "GridConfig",
    "IngestConfig",
    "InterpolateConfig",
    "PhysicsConfig",
    "QualityConfig",
    "Region",
    "ReportConfig",
    "Section",
    "SegmentsConfig",
    "SourceMapping",
    "SplitConfig",
    "TrainConfig",
    "WarehouseConfig",
    "WindowsConfig",
    "load_config",
    "utc_naive",
]
