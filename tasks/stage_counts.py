"""Rows into and out of each stage and the rows each cleaning rule removed: `quality_counts`."""

from dataclasses import dataclass

import duckdb

from tasks import schema, warehouse


@dataclass(frozen=True)
class StageCounts:
    """Rows into and out of one stage, and the rows removed per reason (they add up)."""

    stage: str
    rows_in: int
    rows_out: int
    removed: dict[str, int]


def record_counts(con: duckdb.DuckDBPyConnection, counts: StageCounts) -> None:
    """Replace the stage's rows in `quality_counts` (inside the caller's transaction)."""
    schema.ensure(con, "quality_counts")
    warehouse.execute(con, "quality_counts_delete_stage", {"stage": counts.stage})
    for reason, rows in sorted(counts.removed.items()):
        warehouse.execute(
            con,
            "quality_counts_insert",
            {
                "stage": counts.stage,
                "reason": reason,
                "rows": rows,
                "rows_in": counts.rows_in,
                "rows_out": counts.rows_out,
            },
        )
