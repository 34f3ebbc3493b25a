"""`prepared.json`: what a published data version is, so later stages never ask the config."""

import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from tasks.config import Config, PriorConfig
from tasks.dataset.files import (
    PREPARED_FILE,
    SCALER_FILE,
    SEGMENTS_FILE,
    TARGET_STATS_FILE,
    TRAFFIC_CELLS_FILE,
    TRIP_POINTS_FILE,
    WINDOWS_FILE,
)
from tasks.dataset.target_stats import load_target_stats
from tasks.dataset.version import SHAPING_SECTIONS
from tasks.paths import DataDir

FILES = {
    "trip_points": TRIP_POINTS_FILE,
    "segments": SEGMENTS_FILE,
    "windows": WINDOWS_FILE,
    "traffic_cells": TRAFFIC_CELLS_FILE,
    "scaler": SCALER_FILE,
    "target_stats": TARGET_STATS_FILE,
}


@dataclass(frozen=True)
class PreparedFacts:
    """The settings and code a data version was made with, and the shape of its windows."""

    data_version: str
    input_steps: int
    step_s: float
    horizons: list[int]
    features: dict[str, list[str]]  # frame → input feature names (as in target_stats.json)
    settings: dict[str, Any] | None  # the shaping config sections; None for older versions
    code_digest: str | None  # sha256 of the shaping code (tasks.versions.code_digest)
    config_digest: str | None  # sha256 of `settings` as sorted JSON
    files: dict[str, str]
    split_months: dict[str, list[str]] | None = None  # a time split's months (and `left_out`)
    partial_months: dict[str, float] | None = None  # month → its share of the median month

    def prior(self) -> PriorConfig:
        """The traffic prior's settings this version was made with (defaults before them)."""
        return PriorConfig(**((self.settings or {}).get("prior") or {}))

    def shaped(self, config: Config) -> Config:
        """`config` with the shaping sections this version was made with (sources stay)."""
        if self.settings is None:
            return config
        sections = [s for s in SHAPING_SECTIONS if s != "sources" and s in self.settings]
        return config.model_validate(
            config.model_dump(mode="json") | {s: self.settings[s] for s in sections}
        )


def load_prepared(folder: Path | str) -> PreparedFacts:
    """The facts of a published version (before `prepared.json`: its target statistics').

    A version prepared before `prepared.json` existed has no settings; callers then keep the
    current config's, as they did.
    """
    path = Path(folder) / PREPARED_FILE
    if path.exists():
        return PreparedFacts(**json.loads(path.read_text()))
    stats = load_target_stats(Path(folder))
    horizons = sorted({int(k.rsplit("-h", 1)[1]) for k in stats.output_scale_m})
    shape = (stats.input_steps, stats.step_s, horizons, stats.features)
    return PreparedFacts(Path(folder).name, *shape, None, None, None, FILES)


def minutes(steps: float, step_s: float) -> float:
    """`steps` of `step_s` seconds, in minutes: the one conversion every stage uses."""
    return steps * step_s / 60.0


def minutes_text(steps: int, step_s: float) -> str:
    """`steps` of `step_s` seconds as minutes for a reader: `10`, `7.5`."""
    return f"{minutes(steps, step_s):g}"


DEFAULT_STEP_S = 120.0  # the step of a version whose folder is gone, as configs default to


def step_of(facts: PreparedFacts | None) -> float:
    """The grid step of a version's facts (DEFAULT_STEP_S when there are none)."""
    return facts.step_s if facts else DEFAULT_STEP_S


def current_facts(data_dir: Path, version: str | None) -> PreparedFacts | None:
    """The facts of `version` in `data_dir`, when it is published there."""
    folder = DataDir(data_dir).prepared(version) if version else None
    return load_prepared(folder) if folder and folder.is_dir() else None
