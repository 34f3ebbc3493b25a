"""Cleaning appended months only: the earlier rows of int_positions_clean never change.

Every rule of the cleaning stage looks at a row and the rows before it of its vessel (the
duplicate of the same time, the gap and speed from the fix before, a jump against the last
kept fix), never at later rows. So when the archive grows only by months after every month
it held, the clean rows so far stay as they are, and the new months are cleaned with each
vessel's last kept fix as context: its gap, trip number and jump state carry on from there.
A file of a month already cleaned, or of one between cleaned months (a backfill), is cleaned
the same way from the first batch it touches on: the rows of those months are deleted and
cleaned again after the last kept fix before them. Each clean is kept as a batch of months
with its removal counts, so the stage's counts stay exact sums of the batches kept.
"""

import hashlib
import json
from collections.abc import Mapping
from typing import Any

import duckdb

from tasks import progress, schema, warehouse
from tasks.cleaning import jumps
from tasks.repo import digest_code
from tasks.stage_counts import StageCounts

CLEAN_CODE = ("sql/staging", "sql/intermediate/clean", "tasks.cleaning", "models.geodesy")


def settings_digest(params: Mapping[str, Any]) -> str:
    """What the clean rows are a function of, besides the inputs: parameters and code."""
    blob = json.dumps({"params": dict(params), "code": digest_code(*CLEAN_CODE)}, default=str)
    return hashlib.sha256(blob.encode()).hexdigest()[:16]


def record_state(
    con: duckdb.DuckDBPyConnection, params: Mapping[str, Any], appended: list[str] | None
) -> None:
    """Remember which inputs and settings int_positions_clean now reflects, and which of its
    months its gate has yet to pass: `appended` added to those (None: every row was rebuilt)."""
    if not warehouse.has_relation(con, "ingest_manifest"):  # rows loaded by hand: no inputs
        warehouse.drop(con, "clean_state")
        return
    earlier = unchecked_months(con)
    unchecked = None if appended is None or earlier is None else sorted({*earlier, *appended})
    rows = warehouse.fetch(con, "ingest_manifest_months")
    months = sorted({m for _, ms in rows for m in ms})
    schema.ensure(con, "clean_state")
    warehouse.execute(con, "clean_state_clear")
    warehouse.execute(
        con,
        "clean_state_insert",
        {"s": settings_digest(params), "h": [sha for sha, _ in rows], "m": months, "u": unchecked},
    )


def unchecked_months(con: duckdb.DuckDBPyConnection) -> list[str] | None:
    """The months of int_positions_clean its gate has not passed since they were cleaned;
    None: every row (rebuilt, or no state kept)."""
    columns = warehouse.fetch(con, "schema_columns", {"table_name": "clean_state"})
    if ("unchecked",) not in columns:  # a state kept before: every row unchecked
        return None
    return warehouse.fetch(con, "clean_state_unchecked_months")[0][0]


def mark_checked(con: duckdb.DuckDBPyConnection) -> None:
    """Every row of int_positions_clean has passed its gate."""
    if warehouse.has_relation(con, "clean_state"):
        schema.ensure(con, "clean_state")
        warehouse.execute(con, "clean_state_mark_checked")


def appended_months(con: duckdb.DuckDBPyConnection, params: Mapping[str, Any]) -> list[str] | None:
    """The months to clean (again) when the archive only gained files under the same settings:
    the new ones, or every month from the first batch a backfilled file touches; None when
    int_positions_clean must be rebuilt."""
    needed = ("clean_state", "int_positions_clean", "ingest_manifest")
    if not all(warehouse.has_relation(con, t) for t in needed):
        return None
    settings, shas, months = warehouse.fetch(con, "clean_state_row")[0]
    manifest = warehouse.fetch(con, "ingest_manifest_months")
    new = [ms for sha, ms in manifest if sha not in set(shas)]
    if settings != settings_digest(params) or len(manifest) - len(new) != len(shas):
        return None
    added = sorted({m for ms in new for m in ms})
    if not added or not months or added[0] > months[-1]:
        return added
    start = _restart_month(con, added[0])
    if start is None or start <= months[0]:
        return None  # the first batch changes: cleaning everything is the same work
    return sorted({m for _, ms in manifest for m in ms if m >= start})


def _restart_month(con: duckdb.DuckDBPyConnection, month: str) -> str | None:
    """Where cleaning must start again for a file of `month`: the first month of the batch that
    holds it, or `month` between batches; None when no batches are kept."""
    if not warehouse.has_relation(con, "clean_batches"):
        return None
    holding = warehouse.fetch(con, "clean_batches_holding", {"m": month})[0][0]
    return holding or month


def append_months(
    con: duckdb.DuckDBPyConnection, params: Mapping[str, Any], months: list[str]
) -> StageCounts:
    """Clean `months` with each vessel's last kept fix before them as context, in place of any
    rows they had (the caller holds the transaction); the stage's counts over every batch."""
    _keep_batches(con)
    if not months:  # nothing new to clean: the other settings changed
        return batch_totals(con)
    again = warehouse.execute(con, "int_positions_clean_delete_from", {"start": months[0]})
    again = again.fetchall()[0][0]
    if again:
        progress.report(f"prepare: cleaning again from {months[0]} on (a file of it arrived)")
    context = warehouse.run_query(con, "int_clean_context", {"months": months})
    con.register("context_rows", context)
    try:
        input_months = {"months": months}
        warehouse.build_temp(con, "int_clean_increment_input", input_months, "stg_positions")
        reasons = warehouse.run_query(con, "int_removal_reasons", params).to_pylist()
        warehouse.build_temp(con, "int_positions_clean", params)
        part = _part_counts(con, params, reasons, context.num_rows)
        warehouse.execute(con, "int_positions_clean_append")
    finally:
        warehouse.drop(con, "temp.int_positions_clean")
        warehouse.drop(con, "temp.stg_positions", "view")
        con.unregister("context_rows")
    record_batch(con, months, part)
    return batch_totals(con)


def _keep_batches(con: duckdb.DuckDBPyConnection) -> None:
    """Create `clean_batches`; a warehouse cleaned before it existed is one batch so far."""
    if warehouse.has_relation(con, "clean_batches"):
        return
    schema.ensure(con, "clean_batches")
    months = warehouse.fetch(con, "clean_state_row")[0][2]
    old = warehouse.fetch(con, "quality_counts_of_clean")
    if months and old:
        removed = {reason: rows for reason, rows, _, _ in old}
        record_batch(con, months, StageCounts("int_positions_clean", old[0][2], old[0][3], removed))


def record_batch(con: duckdb.DuckDBPyConnection, months: list[str], part: StageCounts) -> None:
    """Keep `part` as the counts of `months`, in place of every batch from their first on."""
    schema.ensure(con, "clean_batches")
    warehouse.execute(con, "clean_batches_delete_from", {"m": months[0]})
    rows = part.removed.items() or [("duplicate", 0)]  # a row per batch holds its rows in/out
    span = {"first": months[0], "last": months[-1], "rows_in": part.rows_in}
    for reason, n in rows:
        params = span | {"reason": reason, "n": n, "rows_out": part.rows_out}
        warehouse.execute(con, "clean_batches_insert", params)


def reset_batches(con: duckdb.DuckDBPyConnection, counts: StageCounts) -> None:
    """After a full clean: one batch of every archived month (none for rows loaded by hand)."""
    if not warehouse.has_relation(con, "ingest_manifest"):
        warehouse.drop(con, "clean_batches")
        return
    months = sorted({m for _, ms in warehouse.fetch(con, "ingest_manifest_months") for m in ms})
    warehouse.drop(con, "clean_batches")
    if months:
        record_batch(con, months, counts)


def batch_totals(con: duckdb.DuckDBPyConnection) -> StageCounts:
    """The cleaning stage's counts: the sums over the batches kept."""
    removed = dict(warehouse.fetch(con, "clean_batches_removed"))
    rows_in, rows_out = warehouse.fetch(con, "clean_batches_rows")[0]
    return StageCounts("int_positions_clean", int(rows_in), int(rows_out), removed)


def _part_counts(
    con: duckdb.DuckDBPyConnection, params: Mapping[str, Any], reasons: list, contexts: int
) -> StageCounts:
    """The appended months' counts: the context rows pass every rule and are not counted."""
    rows_out = warehouse.fetch(con, "int_positions_clean_temp_rows")[0][0]
    removed = {r["removal_reason"]: r["rows"] for r in reasons if r["removal_reason"]}
    passed = sum(r["rows"] for r in reasons if r["removal_reason"] is None)
    removed["duplicate"] = passed - rows_out
    removed["jump"] = jumps.remove_jumps(con, params)
    rows_in = sum(r["rows"] for r in reasons) - contexts
    kept = rows_out - removed["jump"] - contexts
    return StageCounts("int_positions_clean", rows_in, kept, removed)
