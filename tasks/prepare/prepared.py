"""`prepared.json`: what a published data version is, so later stages never ask the config."""

import hashlib
import json
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

from prefect import task

from tasks import atomic
from tasks.config import Config
from tasks.layout import (
    PREPARED_FILE,
    SCALER_FILE,
    SEGMENTS_FILE,
    TARGET_STATS_FILE,
    TRIP_POINTS_FILE,
    WINDOWS_FILE,
)
from tasks.prepare.target_stats import load_target_stats
from tasks.prepare.versions import SHAPING_SECTIONS, code_digest

FILES = {
    "trip_points": TRIP_POINTS_FILE,
    "segments": SEGMENTS_FILE,
    "windows": WINDOWS_FILE,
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

    def shaped(self, config: Config) -> Config:
        """`config` with the shaping sections this version was made with (sources stay)."""
        if self.settings is None:
            return config
        sections = [s for s in SHAPING_SECTIONS if s != "sources" and s in self.settings]
        return config.model_validate(
            config.model_dump(mode="json") | {s: self.settings[s] for s in sections}
        )


def describe(
    folder: Path,
    version: str,
    settings: dict[str, Any],
    months: dict[str, list[str]] | None = None,
    partial: dict[str, float] | None = None,
) -> Path:
    """Write `prepared.json` into a staged version folder (after its target statistics).

    `settings` are the shaping sections the version was made with (`shaping_settings`);
    `months` a time split's months per split, `partial` the partial months.
    """
    stats = load_target_stats(folder)
    facts = PreparedFacts(
        data_version=version,
        input_steps=stats.input_steps,
        step_s=stats.step_s,
        horizons=sorted(settings["windows"]["horizons"]),
        features=stats.features,
        settings=settings,
        code_digest=code_digest(),
        config_digest=hashlib.sha256(json.dumps(settings, sort_keys=True).encode()).hexdigest(),
        files=FILES,
        split_months=months,
        partial_months=partial,
    )
    target = Path(folder) / PREPARED_FILE
    return atomic.write_text(target, json.dumps(asdict(facts), indent=1))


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


@task(task_run_name="describe-{version}")
def describe_task(
    staging: str,
    version: str,
    settings: dict[str, Any],
    months: dict[str, list[str]] | None = None,
    partial: dict[str, float] | None = None,
) -> str:
    """Prefect task over `describe`."""
    return str(describe(Path(staging), version, settings, months, partial))
