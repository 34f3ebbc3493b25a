"""Hand-written canonical position rows loaded as `stg_positions` into a DuckDB connection."""

from datetime import datetime, timedelta

import duckdb

from tasks.cleaning import sql_stages
from tasks.config import CleanConfig

T0 = datetime(2020, 12, 1, 0, 0, 0)
COLUMNS = (
    "mmsi bigint, ts timestamp, lat double, lon double, sog_kn double, cog_deg double, "
    "heading_deg double, ship_type integer, kinematics_derived boolean, source varchar, "
    "source_file varchar"
)


def row(mmsi: int = 366999618, minutes: float = 0, **values) -> dict:
    """One canonical row with sensible defaults; override any column by keyword."""
    base = {
        "mmsi": mmsi,
        "ts": T0 + timedelta(minutes=minutes),
        "lat": 40.6,
        "lon": -74.0,
        "sog_kn": 10.0,
        "cog_deg": 90.0,
        "heading_deg": 90.0,
        "ship_type": 70,
        "kinematics_derived": False,
        "source": "noaa",
        "source_file": "a.csv",
    }
    return base | values


def load_rows(con: duckdb.DuckDBPyConnection, rows: list[dict]) -> None:
    """Replace `stg_positions` with exactly these rows."""
    con.execute(f"create or replace table stg_positions ({COLUMNS})")
    names = list(rows[0])
    placeholders = ", ".join(f"${n}" for n in names)
    for r in rows:
        con.execute(f"insert into stg_positions ({', '.join(names)}) values ({placeholders})", r)


def clean(con: duckdb.DuckDBPyConnection, rows: list[dict], **overrides) -> sql_stages.StageCounts:
    """Load rows and build `int_positions_clean` under a [clean] config with overrides."""
    load_rows(con, rows)
    config = CleanConfig(**({"ship_types": "all"} | overrides))
    return sql_stages.build_clean(con, sql_stages.clean_params(config, {}))
