"""Data-quality gates: Great Expectations suites on pandas frames, exact checks in DuckDB."""

import json
import logging
import os
from collections.abc import Mapping
from dataclasses import asdict, dataclass, field
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

import duckdb
import pandas as pd
from prefect import task

from tasks import warehouse
from tasks.config import CleanConfig, QualityConfig, WarehouseConfig

RESULTS_DDL = """
create table if not exists quality_results (
    gate varchar not null,
    checked_at timestamp not null,
    gate_success boolean not null,
    rows_total bigint not null,
    rows_validated bigint not null,
    sampled boolean not null,
    expectation varchar not null,
    "column" varchar,
    success boolean not null,
    observed varchar,
    unexpected_count bigint
)
"""
TIMESTAMP_TYPES = ["datetime64[us]", "datetime64[ns]"]


class GateFailed(RuntimeError):
    """A data-quality gate whose expectations did not all hold; the flow stops here."""


@dataclass(frozen=True)
class Check:
    """The outcome of one expectation or exact check."""

    expectation: str
    column: str | None
    success: bool
    observed: str | None = None
    unexpected_count: int | None = None


@dataclass(frozen=True)
class GateResult:
    """A gate's verdict over one table, with every check it ran."""

    gate: str
    success: bool
    rows_total: int
    rows_validated: int
    sampled: bool
    checks: list[Check] = field(default_factory=list)
    checked_at: datetime = field(default_factory=lambda: datetime.now(UTC).replace(tzinfo=None))

    def failures(self) -> list[Check]:
        """The checks that failed."""
        return [c for c in self.checks if not c.success]


def _expectations(gate: str, clean: CleanConfig) -> list[Any]:
    import great_expectations.expectations as gxe

    between, not_null = gxe.ExpectColumnValuesToBeBetween, gxe.ExpectColumnValuesToNotBeNull
    typed = gxe.ExpectColumnValuesToBeInTypeList
    keys = [not_null(column=c) for c in ("mmsi", "ts", "lat", "lon")]
    if gate == "stg_positions":
        return [
            *keys,
            typed(column="mmsi", type_list=["int64"]),
            typed(column="ts", type_list=TIMESTAMP_TYPES),
            typed(column="lat", type_list=["float64"]),
            typed(column="lon", type_list=["float64"]),
            gxe.ExpectColumnToExist(column="source"),
            gxe.ExpectColumnToExist(column="source_file"),
        ]
    ranges = [
        between(column="lat", min_value=-90, max_value=90),
        between(column="lon", min_value=-180, max_value=180),
        between(column="cog_deg", min_value=0, max_value=360, strict_max=True),
        between(column="sog_kn", min_value=clean.min_sog_kn, max_value=clean.max_sog_kn),
    ]
    if gate == "int_positions_clean":
        return [*keys, *ranges]
    gap = between(column="gap_s", min_value=0, max_value=clean.trip_gap_min * 60)
    return [*keys, not_null(column="trip_id"), *ranges, gap]


def _exact_checks(gate: str, clean: CleanConfig) -> list[tuple[str, dict[str, Any]]]:
    params = {"min_points": clean.min_points, "trip_gap_s": clean.trip_gap_min * 60}
    return {
        "stg_positions": [],
        "int_positions_clean": [("check_duplicate_positions", params)],
        "int_trips": [("check_short_vessels", params), ("check_trip_gaps", params)],
    }[gate]


def sample_frame(
    con: duckdb.DuckDBPyConnection, table: str, quality: QualityConfig
) -> tuple[pd.DataFrame, int, bool]:
    """The whole table as pandas if it fits `max_rows`, else a deterministic sample of it."""
    total = warehouse.scalar(con, f"select count(*) from {table}")
    if total <= quality.max_rows:
        return con.sql(f"select * from {table}").df(), total, False
    sql = f"select * from {table} order by hash(mmsi, ts, $seed::bigint) limit $n"
    return con.sql(sql, params={"seed": quality.seed, "n": quality.max_rows}).df(), total, True


def _run_suite(gate: str, frame: pd.DataFrame, expectations: list[Any]) -> list[Check]:
    import great_expectations as gx
    from great_expectations.data_context.types.base import ProgressBarsConfig

    for name in ("great_expectations", "great_expectations.data_context.types.base"):
        logging.getLogger(name).setLevel(logging.WARNING)
    context = gx.get_context(mode="ephemeral")
    context.variables.progress_bars = ProgressBarsConfig(globally=False)
    batch = (
        context.data_sources.add_pandas(f"{gate}_source")
        .add_dataframe_asset(gate)
        .add_batch_definition_whole_dataframe(f"{gate}_whole")
    )
    suite = context.suites.add(gx.ExpectationSuite(name=gate, expectations=expectations))
    validation = context.validation_definitions.add(
        gx.ValidationDefinition(name=f"{gate}_gate", data=batch, suite=suite)
    )
    outcome = validation.run(batch_parameters={"dataframe": frame})
    return [_check_of(result) for result in outcome.results]


def _check_of(result: Any) -> Check:
    config, details = result.expectation_config, result.result or {}
    observed = details.get("observed_value", details.get("partial_unexpected_list"))
    return Check(
        expectation=config.type,
        column=config.kwargs.get("column"),
        success=bool(result.success),
        observed=None if observed is None else json.dumps(observed, default=str)[:500],
        unexpected_count=details.get("unexpected_count"),
    )


def validate_table(
    con: duckdb.DuckDBPyConnection, gate: str, clean: CleanConfig, quality: QualityConfig
) -> GateResult:
    """Run the gate for `gate` (a table name): its GX suite, then its exact DuckDB checks."""
    frame, total, sampled = sample_frame(con, gate, quality)
    checks = _run_suite(gate, frame, _expectations(gate, clean))
    for stem, params in _exact_checks(gate, clean):
        value = warehouse.run_query(con, stem, params).to_pylist()[0]["value"]
        checks.append(Check(stem, None, value == 0, str(value), int(value)))
    success = all(c.success for c in checks)
    return GateResult(gate, success, total, len(frame), sampled, checks)


def store_result(con: duckdb.DuckDBPyConnection, result: GateResult, data_dir: Path) -> Path:
    """Replace the gate's rows in `quality_results` and write its JSON atomically."""
    folder = Path(data_dir) / "quality"
    folder.mkdir(parents=True, exist_ok=True)
    target = folder / f"{result.gate}.json"
    tmp = target.with_suffix(".json.tmp")
    tmp.write_text(json.dumps(asdict(result), default=str, indent=1))
    with warehouse.transaction(con):
        con.execute(RESULTS_DDL)
        con.execute("delete from quality_results where gate = $gate", {"gate": result.gate})
        for check in result.checks:
            con.execute(
                "insert into quality_results values "
                "($g, $t, $gs, $rt, $rv, $s, $e, $c, $ok, $obs, $n)",
                {
                    "g": result.gate,
                    "t": result.checked_at,
                    "gs": result.success,
                    "rt": result.rows_total,
                    "rv": result.rows_validated,
                    "s": result.sampled,
                    "e": check.expectation,
                    "c": check.column,
                    "ok": check.success,
                    "obs": check.observed,
                    "n": check.unexpected_count,
                },
            )
    os.replace(tmp, target)
    return target


def describe_failure(result: GateResult) -> str:
    """A message naming the suite and each failed expectation."""
    lines = [f"data-quality gate {result.gate!r} failed:"]
    for check in result.failures():
        where = f" on column {check.column!r}" if check.column else ""
        count = f", {check.unexpected_count:,} unexpected rows" if check.unexpected_count else ""
        lines.append(f"  {check.expectation}{where}{count} (observed {check.observed})")
    return "\n".join(lines)


@task(task_run_name="gate-{gate}")
def gate_task(
    data_dir: str,
    gate: str,
    clean: CleanConfig,
    quality: QualityConfig,
    settings: WarehouseConfig,
) -> Mapping[str, Any]:
    """Prefect task: validate, store the result, and raise `GateFailed` if the gate fails."""
    con = warehouse.connect(data_dir, settings=settings)
    try:
        result = validate_table(con, gate, clean, quality)
        store_result(con, result, data_dir)
    finally:
        con.close()
    if not result.success:
        raise GateFailed(describe_failure(result))
    return {"gate": gate, "rows_validated": result.rows_validated, "sampled": result.sampled}
