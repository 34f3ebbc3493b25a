"""What a data version is: per-month hashes of the inputs, the shaping config and code."""

import hashlib
import json
from pathlib import Path
from typing import Any

import duckdb

from tasks import warehouse
from tasks.config import Config
from tasks.paths import DataDir
from tasks.repo import digest_code

SHAPING_SECTIONS = ("clean", "sources", "interpolate", "segments", "split", "windows", "prior")
SHAPING_CODE = (  # by package: a file added or moved inside one is in the digest
    "sql/staging",
    "sql/intermediate",
    "tasks.trajectory",
    "tasks.cleaning",
    "tasks.prepare.trip_points",
    "tasks.prepare.split",
    "tasks.prepare.windows",
    "tasks.prepare.window_facts",
    "tasks.prepare.traffic_cells",
    "tasks.prepare.prior_parts",
    "tasks.dataset",
    "models.geodesy",
)


def code_digest() -> str:
    """Hash of the SQL files and the modules that shape the prepared data."""
    return digest_code(*SHAPING_CODE)


def shaping_settings(config: Config) -> dict[str, Any]:
    """The config sections that shape the prepared data, as JSON values."""
    dumped = config.model_dump(mode="json")
    return {name: dumped[name] for name in SHAPING_SECTIONS}


def month_versions(con: duckdb.DuckDBPyConnection) -> dict[str, str]:
    """Each ingested month's version: 16 hex digits of the files that hold its rows."""
    return {
        month: hashlib.sha256(json.dumps(shas).encode()).hexdigest()[:16]
        for month, shas in warehouse.fetch(con, "version_month_files")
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
    columns = warehouse.fetch(con, "schema_columns", {"table_name": "data_versions"})
    if ("months",) not in columns:  # prepared before months were recorded, opened read-only
        return None
    rows = warehouse.fetch(con, "version_current_months")
    return json.loads(rows[0][0]) if rows and rows[0][0] else None


def prepared_dir(data_dir: Path, version: str) -> Path:
    """Where a published data version's files live."""
    return DataDir(data_dir).prepared(version)


def current_version(con: duckdb.DuckDBPyConnection) -> str | None:
    """The data version the warehouse's prepared tables point at, if any."""
    if not warehouse.has_relation(con, "data_versions"):
        return None
    rows = warehouse.fetch(con, "version_current")
    return rows[0][0] if rows else None
