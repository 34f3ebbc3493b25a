"""The SQL stages from `stg_positions` to `fct_trips`, each with its removal counts."""

from collections.abc import Mapping
from datetime import datetime
from pathlib import Path
from typing import Any

import duckdb

from tasks import progress, warehouse
from tasks.cleaning import clean_increment, jumps
from tasks.config import CleanConfig, SourceMapping, WarehouseConfig, utc_naive
from tasks.lazy_task import task
from tasks.ship_types import codes_for
from tasks.stage_counts import StageCounts, record_counts

# Repeated-digit and sequential fillers that transponders are shipped with; not real ships.
JUNK_MMSI = [111111111 * d for d in range(2, 8)] + [123456789, 234567890, 345678900]
EARLIEST, LATEST = datetime(1900, 1, 1), datetime(2200, 1, 1)


def clean_params(config: CleanConfig, sources: Mapping[str, SourceMapping]) -> dict[str, Any]:
    """Bound parameters of the cleaning stage, from the [clean] section and declared sources."""
    region = config.region
    return {
        "validate_mmsi": config.validate_mmsi,
        "anonymised_sources": [name for name, s in sources.items() if not s.mmsi_is_real],
        "junk_mmsi": JUNK_MMSI,
        "lon_min": region.lon_min if region else -180.0,
        "lon_max": region.lon_max if region else 180.0,
        "lat_min": region.lat_min if region else -90.0,
        "lat_max": region.lat_max if region else 90.0,
        "time_start": utc_naive(config.time_start) or EARLIEST,
        "time_end": utc_naive(config.time_end) or LATEST,
        "all_ship_types": config.ship_types == "all",
        "ship_type_codes": [] if config.ship_types == "all" else codes_for(config.ship_types),
        "require_kinematics": config.require_kinematics,
        "max_sog_kn": config.max_sog_kn,
        "min_sog_kn": config.min_sog_kn,
        "trip_gap_s": config.trip_gap_min * 60.0,
    }


def _count(con: duckdb.DuckDBPyConnection, relation: str) -> int:
    return con.table(relation).shape[0]


def _refuse_empty_selection(removed: dict[str, int], passed: int) -> None:
    """Stop when the region, time range or ship types leave no rows, naming the setting."""
    if passed:
        return
    settings = {
        "out_of_region": "clean.region",
        "out_of_time_range": "clean.time_start / clean.time_end",
        "ship_type": "clean.ship_types",
    }
    named = [f"{settings[r]} removed {removed[r]:,} rows" for r in settings if removed.get(r)]
    if named:  # an empty selection, not bad data: say which setting emptied it
        raise warehouse.StageError(f"no positions are left after cleaning: {'; '.join(named)}")


def build_clean(con: duckdb.DuckDBPyConnection, params: Mapping[str, Any]) -> StageCounts:
    """Build `int_positions_clean` (jumps removed) and its removal counts in one transaction."""
    return build_clean_months(con, params)[0]


def build_clean_months(
    con: duckdb.DuckDBPyConnection, params: Mapping[str, Any]
) -> tuple[StageCounts, list[str] | None]:
    """`build_clean`, cleaning only the months `clean_increment.appended_months` names (which
    it returns; None: it cleaned every row)."""
    if not warehouse.has_relation(con, "stg_positions"):
        raise warehouse.StageError("the archive is empty: run `vessel-pinn ingest FILE` first")
    with warehouse.transaction(con):
        months = clean_increment.appended_months(con, params)
        if months is None:
            counts = _clean_everything(con, params)
            clean_increment.reset_batches(con, counts)
        else:
            progress.report(f"prepare: cleaning only the months {months or 'none'}")
            counts = clean_increment.append_months(con, params, months)
        record_counts(con, counts)
        clean_increment.record_state(con, params, months)
    return counts, months


def _clean_everything(con: duckdb.DuckDBPyConnection, params: Mapping[str, Any]) -> StageCounts:
    """`int_positions_clean` from every archived row (inside the caller's transaction)."""
    reasons = warehouse.run_query(con, "int_removal_reasons", params).to_pylist()
    rows_out = warehouse.build(con, "int_positions_clean", params)
    removed = {r["removal_reason"]: r["rows"] for r in reasons if r["removal_reason"]}
    passed = sum(r["rows"] for r in reasons if r["removal_reason"] is None)
    removed["duplicate"] = passed - rows_out
    removed["jump"] = jumps.remove_jumps(con, params)
    rows_out -= removed["jump"]
    _refuse_empty_selection(removed, passed)
    rows_in = sum(r["rows"] for r in reasons)
    return StageCounts("int_positions_clean", rows_in, rows_out, removed)


def build_trips(con: duckdb.DuckDBPyConnection, config: CleanConfig) -> list[StageCounts]:
    """Build `int_tracks`, the `int_trips` view and `fct_trips`, with counts, in one transaction."""
    params = {"min_points": config.min_points}
    with warehouse.transaction(con):
        rows_in = _count(con, "int_positions_clean")
        warehouse.build(con, "int_tracks", params)
        tracked = warehouse.fetch(con, "int_tracked_points")[0][0]
        warehouse.build(con, "int_trips", params)
        trips_out = _count(con, "int_trips")
        warehouse.build(con, "fct_trips", params)
        counts = [
            StageCounts("int_tracks", rows_in, tracked, {"short_track": rows_in - tracked}),
            StageCounts("int_trips", tracked, trips_out, {"none": tracked - trips_out}),
        ]
        for stage in counts:
            record_counts(con, stage)
    return counts


def table_counts(con: duckdb.DuckDBPyConnection) -> dict[str, int]:
    """Row counts of every stage relation that exists, in pipeline order."""
    names = [
        "stg_positions",
        "int_positions_clean",
        "int_tracks",
        "int_trips",
        "fct_trips",
        "fct_trip_points",
        "fct_segments",
        "fct_windows",
        "fct_traffic_cells",
    ]
    return {name: _count(con, name) for name in names if warehouse.has_relation(con, name)}


@task(task_run_name="plan-clean")
def plan_clean_task(
    data_dir: Path, config: CleanConfig, sources: dict, settings: WarehouseConfig
) -> list[str] | None:
    """The months the cleaning stage will clean alone (None: every row), for the gate before."""
    with warehouse.connect(data_dir, read_only=True, settings=settings) as con:
        return clean_increment.appended_months(con, clean_params(config, sources))


@task(task_run_name="sql-clean")
def build_clean_task(
    data_dir: Path, config: CleanConfig, sources: dict, settings: WarehouseConfig
) -> tuple[StageCounts, list[str] | None]:
    """Prefect task over `build_clean_months`."""
    progress.report("prepare: cleaning and deduplicating positions")
    with warehouse.connect(data_dir, settings=settings) as con:
        return build_clean_months(con, clean_params(config, sources))


@task(task_run_name="sql-trips")
def build_trips_task(
    data_dir: Path, config: CleanConfig, settings: WarehouseConfig
) -> list[StageCounts]:
    """Prefect task over `build_trips`."""
    progress.report("prepare: tracks and trips")
    with warehouse.connect(data_dir, settings=settings) as con:
        return build_trips(con, config)


def month_positions(con: duckdb.DuckDBPyConnection) -> dict[str, int]:
    """Every archive month and the reports ingested for it."""
    if not warehouse.has_relation(con, "stg_positions"):
        return {}
    rows = warehouse.run_query(con, "int_month_positions", {}).to_pylist()
    return {row["month"]: row["positions"] for row in rows}


@task(task_run_name="month-positions")
def month_positions_task(data_dir: Path, settings: WarehouseConfig) -> dict[str, int]:
    """Prefect task over `month_positions`."""
    with warehouse.connect(data_dir, read_only=True, settings=settings) as con:
        return month_positions(con)
