"""Publishing a data version: staged in a folder, described, renamed into place, made current."""

import hashlib
import json
import os
import shutil
from dataclasses import asdict
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

import duckdb

from tasks import atomic, schema, warehouse
from tasks.config import WarehouseConfig
from tasks.dataset.facts import FILES, PreparedFacts
from tasks.dataset.files import (
    PREPARED_FILE,
    SEGMENTS_FILE,
    TRAFFIC_CELLS_FILE,
    TRIP_POINTS_FILE,
    WINDOWS_FILE,
)
from tasks.dataset.target_stats import load_target_stats
from tasks.dataset.version import (
    code_digest,
    current_version,
    data_version,
    month_versions,
    prepared_dir,
)
from tasks.lazy_task import task
from tasks.paths import DataDir
from tasks.stage_counts import StageCounts, record_counts

PUBLISHED_MARTS = (
    "fct_trip_points",
    "fct_segments",
    "fct_windows",
    "fct_traffic_cells",
    "fct_split_summary",
)


def staging_dir(data_dir: Path, version: str) -> Path:
    """A fresh folder to build a version in; published only by `publish`."""
    for stale in DataDir(data_dir).stale_staging():  # left by a crashed prepare
        shutil.rmtree(stale, ignore_errors=True)
    folder = DataDir(data_dir).staging(version, os.getpid())
    folder.mkdir(parents=True)
    return folder


def publish(
    con: duckdb.DuckDBPyConnection,
    data_dir: Path,
    staging: Path,
    version: str,
    segments_counts: StageCounts,
    counts: dict[str, Any],
    months: dict[str, str] | None = None,
) -> Path:
    """Move the staged version into place; swap views, tables and the current version at once."""
    final = prepared_dir(data_dir, version)
    shutil.rmtree(final, ignore_errors=True)
    os.replace(staging, final)
    relative = final.relative_to(Path(data_dir).resolve())
    files = {
        "trip_points_file": str(relative / TRIP_POINTS_FILE),
        "segments_file": str(final / SEGMENTS_FILE),
        "windows_file": str(relative / WINDOWS_FILE),
        "traffic_cells_file": str(relative / TRAFFIC_CELLS_FILE),
    }
    with warehouse.transaction(con):
        schema.ensure(con, "data_versions")
        for stem in PUBLISHED_MARTS:
            warehouse.build(con, stem, files)
        record_counts(con, segments_counts)
        warehouse.execute(con, "data_versions_unset_current")
        warehouse.execute(con, "data_versions_delete", {"v": version})
        warehouse.execute(
            con,
            "data_versions_insert",
            {
                "v": version,
                "t": datetime.now(UTC).replace(tzinfo=None),
                "f": str(final),
                "c": json.dumps(counts),
                "m": json.dumps(months or {}),
            },
        )
    return final


def plan_version(
    data_dir: Path, settings: dict[str, Any], resources: WarehouseConfig
) -> tuple[str, dict[str, str], bool]:
    """The data version the settings and archive call for, its month versions, and whether it
    is already published."""
    with warehouse.connect(Path(data_dir), settings=resources) as con:
        if not warehouse.has_relation(con, "ingest_manifest"):
            raise warehouse.StageError("the archive is empty: run `vessel-pinn ingest FILE` first")
        version = data_version(con, settings)
        done = current_version(con) == version and prepared_dir(Path(data_dir), version).is_dir()
        return version, month_versions(con), done


def up_to_date(
    data_dir: Path, settings: dict[str, Any], resources: WarehouseConfig
) -> dict[str, Any] | None:
    """The outcome of a prepare with nothing to do (prepare_flow's own), else None."""
    version, _, published = plan_version(data_dir, settings, resources)
    return unchanged_outcome(version) if published else None


def unchanged_outcome(version: str) -> dict[str, Any]:
    """What a prepare that found its version already published reports."""
    return {"data_version": version, "status": "up to date", "stages": []}


@task(task_run_name="plan-data-version")
def plan_version_task(
    data_dir: Path, settings: dict[str, Any], resources: WarehouseConfig
) -> tuple[str, dict[str, str], bool]:
    """Prefect task over `plan_version`."""
    return plan_version(data_dir, settings, resources)


@task(task_run_name="staging-{version}")
def staging_task(data_dir: Path, version: str) -> str:
    """A fresh staging folder for this version."""
    return str(staging_dir(Path(data_dir), version))


@task(task_run_name="publish-{version}")
def publish_task(
    data_dir: Path,
    staging: str,
    version: str,
    segments_counts: StageCounts,
    counts: dict[str, Any],
    months: dict[str, str],
    settings: WarehouseConfig,
) -> str:
    """Prefect task over `publish`."""
    with warehouse.connect(Path(data_dir), settings=settings) as con:
        final = publish(
            con, Path(data_dir), Path(staging), version, segments_counts, counts, months
        )
        return str(final)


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
