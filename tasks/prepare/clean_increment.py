"""Cleaning appended months only: the earlier rows of int_positions_clean never change.

Every rule of the cleaning stage looks at a row and the rows before it of its vessel (the
duplicate of the same time, the gap and speed from the fix before, a jump against the last
kept fix), never at later rows. So when the archive grows only by months after every month
it held, the clean rows so far stay as they are, and the new months are cleaned with each
vessel's last kept fix as context: its gap, trip number and jump state carry on from there.
"""

import hashlib
import json
from collections.abc import Mapping
from typing import Any

import duckdb

from tasks import warehouse
from tasks.layout import digest_files
from tasks.prepare import jumps
from tasks.prepare.quality import StageCounts

CLEAN_CODE = (
    "sql/staging/stg_positions.sql",
    "sql/intermediate/int_positions_flagged.sql",
    "sql/intermediate/int_positions_clean.sql",
    "sql/intermediate/int_removal_reasons.sql",
    "sql/intermediate/int_jump_candidates.sql",
    "sql/intermediate/int_clean_context.sql",
    "tasks/prepare/jumps.py",
    "tasks/prepare/sql_stages.py",
    "tasks/prepare/clean_increment.py",
    "models/geodesy.py",
)
STATE_DDL = """
create or replace table clean_state (settings varchar not null, shas varchar[] not null,
    months varchar[] not null, unchecked varchar[])
"""
UNCHECKED_KEPT = (
    "select count(*) from duckdb_columns() "
    "where table_name = 'clean_state' and column_name = 'unchecked'"
)
UNCHECKED_DDL = "alter table clean_state add column if not exists unchecked varchar[]"
MANIFEST = "select sha256, months from ingest_manifest order by sha256"
OLD_COUNTS = (
    "select reason, rows_removed, rows_in, rows_out from quality_counts "
    "where stage = 'int_positions_clean'"
)
CLEAN_TEMP = "create temp table int_positions_clean as\n"
APPEND = """
insert into warehouse.main.int_positions_clean by name
select new.* replace (new.trip_seq + coalesce(context.trip_seq - 1, 0) as trip_seq)
from temp.int_positions_clean as new left join context_rows as context using (mmsi)
where new.ts > coalesce(context.ts, '-infinity'::timestamp)
"""


def settings_digest(params: Mapping[str, Any]) -> str:
    """What the clean rows are a function of, besides the inputs: parameters and code."""
    blob = json.dumps({"params": dict(params), "code": digest_files(CLEAN_CODE)}, default=str)
    return hashlib.sha256(blob.encode()).hexdigest()[:16]


def record_state(
    con: duckdb.DuckDBPyConnection, params: Mapping[str, Any], appended: list[str] | None
) -> None:
    """Remember which inputs and settings int_positions_clean now reflects, and which of its
    months its gate has yet to pass: `appended` added to those (None: every row was rebuilt)."""
    if not warehouse.has_relation(con, "ingest_manifest"):  # rows loaded by hand: no inputs
        con.execute("drop table if exists clean_state")
        return
    earlier = unchecked_months(con)
    unchecked = None if appended is None or earlier is None else sorted({*earlier, *appended})
    rows = con.execute(MANIFEST).fetchall()
    months = sorted({m for _, ms in rows for m in ms})
    con.execute(STATE_DDL)
    con.execute(
        "insert into clean_state values ($s, $h, $m, $u)",
        {"s": settings_digest(params), "h": [sha for sha, _ in rows], "m": months, "u": unchecked},
    )


def unchecked_months(con: duckdb.DuckDBPyConnection) -> list[str] | None:
    """The months of int_positions_clean its gate has not passed since they were cleaned;
    None: every row (rebuilt, or no state kept)."""
    if warehouse.scalar(con, UNCHECKED_KEPT) == 0:  # a state kept before: every row unchecked
        return None
    return con.execute("select unchecked from clean_state").fetchall()[0][0]


def mark_checked(con: duckdb.DuckDBPyConnection) -> None:
    """Every row of int_positions_clean has passed its gate."""
    if warehouse.has_relation(con, "clean_state"):
        con.execute(UNCHECKED_DDL)
        con.execute("update clean_state set unchecked = []")


def appended_months(con: duckdb.DuckDBPyConnection, params: Mapping[str, Any]) -> list[str] | None:
    """The new months when the archive grew only by later months under the same settings;
    None when int_positions_clean must be rebuilt."""
    needed = ("clean_state", "int_positions_clean", "ingest_manifest")
    if not all(warehouse.has_relation(con, t) for t in needed):
        return None
    settings, shas, months = con.execute(
        "select settings, shas, months from clean_state"
    ).fetchall()[0]
    manifest = con.execute(MANIFEST).fetchall()
    new = [ms for sha, ms in manifest if sha not in set(shas)]
    if settings != settings_digest(params) or len(manifest) - len(new) != len(shas):
        return None
    added = sorted({m for ms in new for m in ms})
    if added and months and added[0] <= months[-1]:
        return None  # a month already cleaned changed: its later rows may have moved
    return added


def _total(con: duckdb.DuckDBPyConnection, part: StageCounts) -> StageCounts:
    """The stage's counts so far plus those of the appended months."""
    old = con.execute(OLD_COUNTS).fetchall()
    removed = {reason: rows for reason, rows, _, _ in old}
    for reason, rows in part.removed.items():
        removed[reason] = removed.get(reason, 0) + rows
    rows_in, rows_out = (old[0][2], old[0][3]) if old else (0, 0)
    return StageCounts(part.stage, rows_in + part.rows_in, rows_out + part.rows_out, removed)


def append_months(
    con: duckdb.DuckDBPyConnection, params: Mapping[str, Any], months: list[str]
) -> StageCounts:
    """Clean `months` with each vessel's last kept fix as context and append them (the caller
    holds the transaction); the stage's counts, old and new together."""
    if not months:  # nothing new to clean: the other settings changed
        return _total(con, StageCounts("int_positions_clean", 0, 0, {}))
    context = warehouse.run_query(con, "int_clean_context", {"months": months})
    con.register("context_rows", context)
    try:
        staged = warehouse.rendered_sql("int_clean_increment_input", {"months": months})
        con.execute(f"create or replace temp view stg_positions as\n{staged}")
        reasons = warehouse.run_query(con, "int_removal_reasons", params).to_pylist()
        sql = warehouse.compiled_sql("int_positions_clean")
        con.execute(CLEAN_TEMP + sql, warehouse.bind_params("int_positions_clean", sql, params))
        part = _part_counts(con, params, reasons, context.num_rows)
        con.execute(APPEND)
    finally:
        con.execute("drop table if exists temp.int_positions_clean")
        con.execute("drop view if exists temp.stg_positions")
        con.unregister("context_rows")
    return _total(con, part)


def _part_counts(
    con: duckdb.DuckDBPyConnection, params: Mapping[str, Any], reasons: list, contexts: int
) -> StageCounts:
    """The appended months' counts: the context rows pass every rule and are not counted."""
    rows_out = warehouse.scalar(con, "select count(*) from temp.int_positions_clean")
    removed = {r["removal_reason"]: r["rows"] for r in reasons if r["removal_reason"]}
    passed = sum(r["rows"] for r in reasons if r["removal_reason"] is None)
    removed["duplicate"] = passed - rows_out
    removed["jump"] = jumps.remove_jumps(con, params)
    rows_in = sum(r["rows"] for r in reasons) - contexts
    kept = rows_out - removed["jump"] - contexts
    return StageCounts("int_positions_clean", rows_in, kept, removed)
