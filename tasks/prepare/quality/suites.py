"""Running a gate: Great Expectations on pandas frames, exact checks in DuckDB, results kept."""

import json
import logging
from collections.abc import Callable, Mapping
from dataclasses import asdict, dataclass, field
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

import duckdb
import pandas as pd

from tasks import atomic, schema, warehouse
from tasks.config import QualityConfig
from tasks.paths import DataDir

ALL_ROWS = "all rows"


class GateFailed(RuntimeError):
    """A data-quality gate whose expectations did not all hold; the flow stops here."""


@dataclass(frozen=True)
class GateSpec:
    """What one gate checks: a GX suite over `relation`, and exact `sql/checks` queries."""

    name: str
    relation: str
    expectations: list[Any]
    exact: list[tuple[str, dict[str, Any]]] = field(default_factory=list)
    sample_keys: tuple[str, ...] = ("mmsi", "ts")  # what the sample hashes: unique per row
    scope: str = ALL_ROWS  # which rows of the relation the gate sees
    on_pass: Callable[[duckdb.DuckDBPyConnection], None] | None = None  # after a pass is stored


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
    """A gate's verdict over one relation, with every check it ran."""

    gate: str
    success: bool
    rows_total: int
    rows_validated: int
    sampled: bool
    checks: list[Check] = field(default_factory=list)
    scope: str = ALL_ROWS
    checked_at: datetime = field(default_factory=lambda: datetime.now(UTC).replace(tzinfo=None))

    def failures(self) -> list[Check]:
        """The checks that failed."""
        return [c for c in self.checks if not c.success]


def sample_frame(
    con: duckdb.DuckDBPyConnection,
    relation: str,
    quality: QualityConfig,
    keys: tuple[str, ...] = ("mmsi", "ts"),
    columns: tuple[str, ...] | None = None,
) -> tuple[pd.DataFrame, int, bool]:
    """`columns` (every one by default) of the whole relation as pandas if it fits `max_rows`,
    else of a deterministic sample: the `max_rows` rows of lowest seeded hash of `keys`."""
    total = warehouse.scalar(con, f"select count(*) from {relation}")
    present = con.sql(f"select * from {relation} limit 0").columns  # a missing one fails in GX
    projection = "*" if columns is None else ", ".join(f'"{c}"' for c in columns if c in present)
    if total <= quality.max_rows:
        return con.sql(f"select {projection} from {relation}").df(), total, False
    for cut in (min(total, quality.max_rows * 11 // 10 + 1000), total):
        params = {"seed": quality.seed, "total": total, "cut": cut, "n": quality.max_rows}
        frame = con.sql(_sample_sql(relation, ", ".join(keys), projection), params=params).df()
        if len(frame) == quality.max_rows:
            break
    return frame, total, True


def _sample_sql(relation: str, keys: str, projection: str) -> str:
    """Rows ranked by a seeded hash of their keys; the filter keeps the sort small."""
    rank = f"hash({keys}, $seed::bigint) % $total::ubigint"
    ranked = f"select * from {relation} where {rank} < $cut::ubigint order by {rank}, {keys}"
    return f"select {projection} from ({ranked} limit $n)"


def checked_columns(expectations: list[Any], keys: tuple[str, ...]) -> tuple[str, ...]:
    """The columns a suite names, after the sample keys: all a gate needs to read."""
    named = [e.column for e in expectations if getattr(e, "column", None)]
    return tuple(dict.fromkeys([*keys, *named]))


def _widened(frame: pd.DataFrame, expectations: list[Any]) -> pd.DataFrame:
    """float32 columns as float64, which GX checks vectorised rather than value by value in
    Python (10x faster); a column whose type an expectation checks keeps its own."""
    import great_expectations.expectations as gxe

    typed = {e.column for e in expectations if isinstance(e, gxe.ExpectColumnValuesToBeInTypeList)}
    narrow = [c for c, t in frame.dtypes.items() if t == "float32" and c not in typed]
    return frame.astype(dict.fromkeys(narrow, "float64")) if narrow else frame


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
    outcome = validation.run(batch_parameters={"dataframe": _widened(frame, expectations)})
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


def validate(con: duckdb.DuckDBPyConnection, spec: GateSpec, quality: QualityConfig) -> GateResult:
    """Run a gate: its GX suite on the (sampled) relation, then its exact DuckDB checks."""
    columns = checked_columns(spec.expectations, spec.sample_keys)
    frame, total, sampled = sample_frame(con, spec.relation, quality, spec.sample_keys, columns)
    checks = _run_suite(spec.name, frame, spec.expectations)
    for stem, params in spec.exact:
        value = warehouse.run_query(con, stem, params).to_pylist()[0]["value"]
        checks.append(Check(stem, None, value == 0, str(value), int(value)))
    success = all(c.success for c in checks)
    return GateResult(spec.name, success, total, len(frame), sampled, checks, spec.scope)


def store_result(con: duckdb.DuckDBPyConnection, result: GateResult, data_dir: Path) -> Path:
    """Replace the gate's rows in `quality_results` and write its JSON atomically."""
    folder = DataDir(data_dir).quality
    folder.mkdir(parents=True, exist_ok=True)
    target = folder / f"{result.gate}.json"
    with atomic.replacing(target) as staged, warehouse.transaction(con):
        staged.write_text(json.dumps(asdict(result), default=str, indent=1))
        schema.ensure(con, "quality_results")
        warehouse.execute(con, "quality_results_delete_gate", {"gate": result.gate})
        for check in result.checks:
            warehouse.execute(
                con,
                "quality_results_insert",
                {
                    "scope": result.scope,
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
    return target


def describe_failure(result: GateResult) -> str:
    """A message naming the suite and each failed expectation."""
    lines = [f"data-quality gate {result.gate!r} failed:"]
    for check in result.failures():
        where = f" on column {check.column!r}" if check.column else ""
        count = f", {check.unexpected_count:,} unexpected rows" if check.unexpected_count else ""
        lines.append(f"  {check.expectation}{where}{count} (observed {check.observed})")
    return "\n".join(lines)


def summary(result: GateResult) -> Mapping[str, Any]:
    """A small, printable record of a gate run."""
    return {
        "gate": result.gate,
        "success": result.success,
        "checks": len(result.checks),
        "failed": len(result.failures()),
        "rows_validated": result.rows_validated,
        "sampled": result.sampled,
        "scope": result.scope,
    }
