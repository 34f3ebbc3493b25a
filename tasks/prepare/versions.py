"""Data versions: per-month hashes of the inputs, the shaping config and code; publishing."""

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
    "tasks/prepare/hermite.py",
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
MONTHS_DDL = "alter table data_versions add column if not exists months json"
MONTH_FILES = """
with files as (select sha256, unnest(months) as month from ingest_manifest)
select month, list(sha256 order by sha256) from files group by month order by month
"""


def code_digest() -> str:
    """Hash of the SQL files and the modules that shape the prepared data."""
    return digest_files(SHAPING_CODE, ".sql")


def shaping_settings(config: Config) -> dict[str, Any]:
    """The config sections that shape the prepared data, as JSON values."""
    dumped = config.model_dump(mode="json")
    return {name: dumped[name] for name in SHAPING_SECTIONS}


def month_versions(con: duckdb.DuckDBPyConnection) -> dict[str, str]:
    """Each ingested month's version: 16 hex digits of the files that hold its rows."""
    return {
        month: hashlib.sha256(json.dumps(shas).encode()).hexdigest()[:16]
        for month, shas in con.execute(MONTH_FILES).fetchall()
    }


def data_version(con: duckdb.DuckDBPyConnection, settings: dict[str, Any]) -> str:
    """16 hex digits naming exactly which months (by version), shaping settings and code made
    the data."""
    months = month_versions(con)
    blob = json.dumps({"months": months, "config": settings, "code": code_digest()}, sort_keys=True)
    return hashlib.sha256(blob.encode()).hexdigest()[:16]


def prepared_months(con: duckdb.DuckDBPyConnection) -> dict[str, str] | None:
    """The month versions the current data version was prepared from (None: none recorded)."""
    if not warehouse.has_relation(con, "data_versions"):
        return None
    columns = {
        name
        for (name,) in con.execute("select name from pragma_table_info('data_versions')").fetchall()
    }
    if "months" not in columns:
        return None
    rows = con.execute("select months from data_versions where is_current").fetchall()
    return json.loads(rows[0][0]) if rows and rows[0][0] else None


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
    }
    with warehouse.transaction(con):
        con.execute(VERSIONS_DDL)
        con.execute(MONTHS_DDL)
        for stem in ("fct_trip_points", "fct_segments", "fct_windows", "fct_split_summary"):
            warehouse.build(con, stem, files)
        record_counts(con, segments_counts)
        con.execute("update data_versions set is_current = false")
        con.execute("delete from data_versions where data_version = $v", {"v": version})
        con.execute(
            "insert into data_versions by name select $v as data_version, $t as prepared_at, "
            "$f as folder, true as is_current, $c as counts, $m as months",
            {
                "v": version,
                "t": datetime.now(UTC).replace(tzinfo=None),
                "f": str(final),
                "c": json.dumps(counts),
                "m": json.dumps(months or {}),
            },
        )
    return final


@task(task_run_name="plan-data-version")
def plan_version_task(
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
