"""Data versions: a content hash of the inputs, the shaping config and code; publishing outputs."""

import hashlib
import json
import os
import shutil
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

import duckdb
from prefect import task

from tasks import warehouse
from tasks.config import Config, WarehouseConfig
from tasks.layout import SEGMENTS_FILE, TRIP_POINTS_FILE, WINDOWS_FILE, digest_files
from tasks.prepare.quality import StageCounts, record_counts

SHAPING_SECTIONS = ("clean", "sources", "interpolate", "segments", "split", "windows")
SHAPING_CODE = (
    "sql/staging",
    "sql/intermediate",
    "tasks/prepare/interpolate.py",
    "tasks/prepare/kinematics.py",
    "tasks/prepare/trip_points.py",
    "tasks/prepare/buckets.py",
    "tasks/prepare/trip_cache.py",
    "tasks/prepare/clean_increment.py",
    "tasks/prepare/sql_stages.py",
    "tasks/prepare/split.py",
    "tasks/prepare/split_stage.py",
    "tasks/prepare/time_split.py",
    "tasks/prepare/scaling.py",
    "tasks/prepare/windows.py",
    "tasks/prepare/relative.py",
    "tasks/prepare/target_stats.py",
    "models/geodesy.py",
    "tasks/prepare/jumps.py",
)
VERSIONS_DDL = """
create table if not exists data_versions (
    data_version varchar primary key,
    prepared_at timestamp not null,
    folder varchar not null,
    is_current boolean not null,
    counts json not null
)
"""


def code_digest() -> str:
    """Hash of the SQL files and the modules that shape the prepared data."""
    return digest_files(SHAPING_CODE, ".sql")


def shaping_settings(config: Config) -> dict[str, Any]:
    """The config sections that shape the prepared data, as JSON values."""
    dumped = config.model_dump(mode="json")
    return {name: dumped[name] for name in SHAPING_SECTIONS}


def data_version(con: duckdb.DuckDBPyConnection, settings: dict[str, Any]) -> str:
    """16 hex digits naming exactly which inputs, shaping settings and code made the data."""
    shas = [r[0] for r in con.execute("select sha256 from ingest_manifest order by 1").fetchall()]
    blob = json.dumps({"inputs": shas, "config": settings, "code": code_digest()}, sort_keys=True)
    return hashlib.sha256(blob.encode()).hexdigest()[:16]


def prepared_dir(data_dir: Path, version: str) -> Path:
    """Where a published data version's files live."""
    return Path(data_dir) / "prepared" / version


def current_version(con: duckdb.DuckDBPyConnection) -> str | None:
    """The data version the warehouse's prepared tables point at, if any."""
    if not warehouse.has_relation(con, "data_versions"):
        return None
    rows = con.execute("select data_version from data_versions where is_current").fetchall()
    return rows[0][0] if rows else None


def staging_dir(data_dir: Path, version: str) -> Path:
    """A fresh folder to build a version in; published only by `publish`."""
    for stale in (Path(data_dir) / "prepared").glob(".staging-*"):  # left by a crashed prepare
        shutil.rmtree(stale, ignore_errors=True)
    folder = Path(data_dir) / "prepared" / f".staging-{version}-{os.getpid()}"
    folder.mkdir(parents=True)
    return folder


def publish(
    con: duckdb.DuckDBPyConnection,
    data_dir: Path,
    staging: Path,
    version: str,
    segments_counts: StageCounts,
    counts: dict[str, Any],
) -> Path:
    """Move the staged version into place; swap views, tables and the current version at once."""
    final = prepared_dir(data_dir, version)
    shutil.rmtree(final, ignore_errors=True)
    os.replace(staging, final)
    files = {
        "trip_points_file": str(final.relative_to(Path(data_dir).resolve()) / TRIP_POINTS_FILE),
        "segments_file": str(final / SEGMENTS_FILE),
        "windows_file": str(final / WINDOWS_FILE),
    }
    with warehouse.transaction(con):
        con.execute(VERSIONS_DDL)
        for stem in ("fct_trip_points", "fct_segments", "fct_windows", "fct_split_summary"):
            warehouse.build(con, stem, files)
        record_counts(con, segments_counts)
        con.execute("update data_versions set is_current = false")
        con.execute("delete from data_versions where data_version = $v", {"v": version})
        con.execute(
            "insert into data_versions values ($v, $t, $f, true, $c)",
            {
                "v": version,
                "t": datetime.now(UTC).replace(tzinfo=None),
                "f": str(final),
                "c": json.dumps(counts),
            },
        )
    return final


@task(task_run_name="plan-data-version")
def plan_version_task(
    data_dir: Path, settings: dict[str, Any], resources: WarehouseConfig
) -> tuple[str, bool]:
    """The data version the settings and archive call for, and whether it is already published."""
    with warehouse.connect(Path(data_dir), settings=resources) as con:
        if not warehouse.has_relation(con, "ingest_manifest"):
            raise warehouse.StageError("the archive is empty: run `vessel-pinn ingest FILE` first")
        version = data_version(con, settings)
        done = current_version(con) == version and prepared_dir(Path(data_dir), version).is_dir()
        return version, done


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
    settings: WarehouseConfig,
) -> str:
    """Prefect task over `publish`."""
    with warehouse.connect(Path(data_dir), settings=settings) as con:
        return str(publish(con, Path(data_dir), Path(staging), version, segments_counts, counts))
