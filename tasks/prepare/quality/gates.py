"""The gates: which expectations each stage boundary checks, and the task that runs one."""

from collections.abc import Callable
from pathlib import Path
from typing import Any

import duckdb
import numpy as np
import pandas as pd

from tasks import progress, warehouse
from tasks.cleaning import clean_increment
from tasks.config import Config, QualityConfig, SplitConfig, WarehouseConfig
from tasks.dataset.files import (
    SEGMENTS_FILE,
    TRAFFIC_CELLS_FILE,
    TRIP_POINTS_FILE,
    WINDOWS_FILE,
    scaled_file,
)
from tasks.lazy_task import task
from tasks.prepare.quality.suites import (
    ALL_ROWS,
    GateFailed,
    GateSpec,
    describe_failure,
    store_result,
    summary,
    validate,
)
from tasks.prepare.trip_points import trip_cache
from tasks.trajectory.kinematics import FEATURES

TIMESTAMP_TYPES = ["datetime64[us]", "datetime64[ns]"]


def gate_params(config: Config) -> dict[str, Any]:
    """The settings the gates need, as plain values (tasks receive these, not the whole tree)."""
    return {
        "min_sog_kn": config.clean.min_sog_kn,
        "max_sog_kn": config.clean.max_sog_kn,
        "min_points": config.clean.min_points,
        "trip_gap_s": config.clean.trip_gap_min * 60.0,
        "step_s": config.interpolate.step_s,
        "max_accel_mps2": config.segments.max_accel_mps2,
        "max_cog_rate_dps": config.segments.max_cog_rate_dps,
        "plausible_fraction": config.segments.plausible_fraction,
        "input_steps": config.windows.input_steps,
        "sectors": config.prior.sectors,
        **split_gate_params(config.split),
    }


def split_gate_params(split: SplitConfig) -> dict[str, Any]:
    """Which splits must not share vessels, and which must follow one another in time."""
    by_time = split.kind == "time"
    own_months = by_time and split.validation_months > 0
    if not by_time:
        apart = ["train", "validation", "test"]
    else:  # past vessels may sail in the test months; validation shares train's months or not
        apart = [] if own_months else ["train", "validation"]
    return {"vessel_splits": apart, "time_split": by_time, "validation_rank": int(own_months)}


def _gx() -> Any:
    import great_expectations.expectations as gxe

    return gxe


def _keys(gxe: Any, columns: tuple[str, ...] = ("mmsi", "ts", "lat", "lon")) -> list[Any]:
    return [gxe.ExpectColumnValuesToNotBeNull(column=c) for c in columns]


def _positions(gxe: Any) -> list[Any]:
    between = gxe.ExpectColumnValuesToBeBetween
    return [
        between(column="lat", min_value=-90, max_value=90),
        between(column="lon", min_value=-180, max_value=180),
        between(column="cog_deg", min_value=0, max_value=360, strict_max=True),
    ]


def _scope_to_months(
    con: duckdb.DuckDBPyConnection, relation: str, months: list | None, which: str
) -> str:
    """Shadow `relation` with a temp view of the rows of `months` alone, when only those are
    new to this gate (the other rows are as they were when they passed it)."""
    if months is None:
        return ALL_ROWS
    warehouse.build_temp(con, f"gate_new_{relation}", {"months": months}, view_of=relation)
    return f"the months {which}: {', '.join(months) or 'none'}"


def stg_positions(con: duckdb.DuckDBPyConnection, p: dict[str, Any]) -> GateSpec:
    """Raw archive rows: columns, types and parseable keys."""
    gxe = _gx()
    typed = gxe.ExpectColumnValuesToBeInTypeList
    expectations = [
        *_keys(gxe),
        typed(column="mmsi", type_list=["int64"]),
        typed(column="ts", type_list=TIMESTAMP_TYPES),
        typed(column="lat", type_list=["float64"]),
        typed(column="lon", type_list=["float64"]),
        gxe.ExpectColumnToExist(column="source"),
        gxe.ExpectColumnToExist(column="source_file"),
    ]
    scope = _scope_to_months(con, "stg_positions", p.get("months"), "cleaned now")
    return GateSpec("stg_positions", "stg_positions", expectations, scope=scope)


def int_positions_clean(con: duckdb.DuckDBPyConnection, p: dict[str, Any]) -> GateSpec:
    """Clean rows: ranges, moving, no jumps, and unique (mmsi, ts) over the whole table."""
    gxe = _gx()
    sog = gxe.ExpectColumnValuesToBeBetween(
        column="sog_kn", min_value=p["min_sog_kn"], max_value=p["max_sog_kn"]
    )
    implied = gxe.ExpectColumnValuesToBeBetween(
        column="implied_kn", min_value=0, max_value=p["max_sog_kn"]
    )
    expectations = [*_keys(gxe), *_positions(gxe), sog, implied]
    months = clean_increment.unchecked_months(con)  # a killed prepare's months included
    scope = _scope_to_months(con, "int_positions_clean", months, "not yet checked")
    exact = [("check_duplicate_positions", p)]
    return GateSpec(
        "int_positions_clean",
        "int_positions_clean",
        expectations,
        exact,
        scope=scope,
        on_pass=clean_increment.mark_checked,
    )


def int_trips(con: duckdb.DuckDBPyConnection, p: dict[str, Any]) -> GateSpec:
    """Trips: gaps within the limit (recomputed from ts) and enough points per vessel."""
    gxe = _gx()
    gap = gxe.ExpectColumnValuesToBeBetween(column="gap_s", min_value=0, max_value=p["trip_gap_s"])
    expectations = [
        *_keys(gxe),
        gxe.ExpectColumnValuesToNotBeNull(column="trip_id"),
        *_positions(gxe),
        gap,
    ]
    exact = [("check_short_vessels", p), ("check_trip_gaps", p)]
    return GateSpec("int_trips", "int_trips", expectations, exact)


def _stage_views(con: duckdb.DuckDBPyConnection, staging: Path, files: dict[str, str]) -> None:
    """Temp views over staged Parquet, so checks see the new data before it is published."""
    for view, file in files.items():
        path = warehouse.sql_literal(str(staging / file))
        con.execute(f"create or replace temp view {view} as select * from read_parquet({path})")


def _scope_to_new_trips(con: duckdb.DuckDBPyConnection, staging: Path, cache: Path) -> str:
    """Shadow `fct_trip_points` with the trips from cache parts that have not passed this gate,
    when some have (those rows are as they were when they passed it)."""
    trips = trip_cache.unchecked_trips(cache)
    if trips is None:
        return ALL_ROWS
    params = {"trip_points_file": str(staging / TRIP_POINTS_FILE), "trip_ids": trips}
    warehouse.build_temp(con, "gate_new_fct_trip_points", params, view_of="fct_trip_points")
    return f"the trips not passed before: {len(trips):,}"


def fct_trip_points(con: duckdb.DuckDBPyConnection, p: dict[str, Any]) -> GateSpec:
    """Interpolated points: finite, in range, uniform steps; motion mostly plausible (with a
    trip cache, on the trips it has not passed before)."""
    staging, cache = Path(p["staging"]), p.get("trip_cache")
    _stage_views(con, staging, {"fct_trip_points": TRIP_POINTS_FILE})
    scope = _scope_to_new_trips(con, staging, Path(cache)) if cache else ALL_ROWS
    gxe = _gx()
    between, mostly = gxe.ExpectColumnValuesToBeBetween, p["plausible_fraction"]
    columns = ("segment_id", "ts", *FEATURES)
    expectations = [
        *_keys(gxe, columns),
        *_positions(gxe),
        between(
            column="accel_mps2",
            min_value=-p["max_accel_mps2"],
            max_value=p["max_accel_mps2"],
            mostly=mostly,
        ),
        between(
            column="cog_rate_dps",
            min_value=-p["max_cog_rate_dps"],
            max_value=p["max_cog_rate_dps"],
            mostly=mostly,
        ),
    ]
    exact = [("check_non_finite_points", p), ("check_uniform_steps", p)]
    keys = ("segment_id", "ts")
    passed = (lambda _: trip_cache.mark_checked(Path(cache))) if cache else None
    return GateSpec(
        "fct_trip_points", "fct_trip_points", expectations, exact, keys, scope, on_pass=passed
    )


def fct_windows(con: duckdb.DuckDBPyConnection, p: dict[str, Any]) -> GateSpec:
    """Windows: every split present, train features in [0, 1], no leakage, exact counts."""
    staging = Path(p["staging"])
    _stage_views(con, staging, {"fct_segments": SEGMENTS_FILE, "fct_windows": WINDOWS_FILE})
    features = np.load(staging / scaled_file("train"), mmap_mode="r")
    train = pd.DataFrame(features, columns=list(FEATURES)).assign(row=np.arange(len(features)))
    con.register("train_features_scaled", train)
    gxe = _gx()
    expectations = [
        gxe.ExpectColumnValuesToBeBetween(column=f, min_value=0, max_value=1) for f in FEATURES
    ]
    exact = [
        ("check_missing_splits", p),
        ("check_vessels_in_two_splits", p),
        ("check_splits_overlap_in_time", p),
        ("check_window_counts", p),
    ]
    return GateSpec("fct_windows", "train_features_scaled", expectations, exact, ("row",))


def fct_traffic_cells(con: duckdb.DuckDBPyConnection, p: dict[str, Any]) -> GateSpec:
    """The traffic prior: counts and sectors in range, built from the training split alone."""
    files = {
        "fct_traffic_cells": TRAFFIC_CELLS_FILE,
        "fct_trip_points": TRIP_POINTS_FILE,
        "fct_segments": SEGMENTS_FILE,
    }
    _stage_views(con, Path(p["staging"]), files)
    gxe = _gx()
    between = gxe.ExpectColumnValuesToBeBetween
    expectations = [
        *_keys(gxe, ("cell_x", "cell_y", "sector", "ref_lat", "lat", "lon")),
        between(column="sector", min_value=0, max_value=p["sectors"] - 1),
        between(column="points", min_value=1),
        between(column="vessel_months", min_value=1),
        between(column="curve_points", min_value=0),
    ]
    exact = [("check_prior_from_training", p)]
    keys = ("cell_x", "cell_y", "sector")
    return GateSpec("fct_traffic_cells", "fct_traffic_cells", expectations, exact, keys)


GATES: dict[str, Callable[[duckdb.DuckDBPyConnection, dict[str, Any]], GateSpec]] = {
    gate.__name__: gate
    for gate in (
        stg_positions,
        int_positions_clean,
        int_trips,
        fct_trip_points,
        fct_windows,
        fct_traffic_cells,
    )
}


@task(task_run_name="gate-{gate}")
def gate_task(
    data_dir: Path,
    gate: str,
    params: dict[str, Any],
    quality: QualityConfig,
    settings: WarehouseConfig,
) -> dict[str, Any]:
    """Validate, store the result, and raise `GateFailed` naming what broke."""
    with warehouse.connect(Path(data_dir), settings=settings) as con:
        spec = GATES[gate](con, params)
        result = validate(con, spec, quality)
        store_result(con, result, Path(data_dir))
        if result.success and spec.on_pass is not None:
            spec.on_pass(con)
    scope = "" if result.scope == ALL_ROWS else f" on {result.scope}"
    verdict = "passed" if result.success else "FAILED"
    progress.report(f"gate {gate}: {verdict} ({len(result.checks)} checks{scope})")
    if not result.success:
        raise GateFailed(describe_failure(result))
    return dict(summary(result))
