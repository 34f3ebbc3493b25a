"""Which rows of int_trips its gate has passed: a digest per vessel and month, `trips_checked`."""

import duckdb

from tasks import schema, warehouse

VIEWS = ("int_trips_vessel_months", "int_trips_changed", "gate_new_int_trips")


def changed_rows(con: duckdb.DuckDBPyConnection) -> int | None:
    """Temp views of int_trips' vessel-months, those changed since its gate last passed, and
    their rows (`gate_new_int_trips`); how many changed, or None when the gate never passed
    here (every row is new to it)."""
    warehouse.build_temp(con, VIEWS[0], {}, view_of=VIEWS[0])
    if not warehouse.has_relation(con, "trips_checked"):
        return None
    for view in VIEWS[1:]:
        warehouse.build_temp(con, view, {}, view_of=view)
    return warehouse.fetch(con, "int_trips_changed_count")[0][0]


def mark_passed(con: duckdb.DuckDBPyConnection) -> None:
    """Record every vessel-month of int_trips as it is now as having passed its gate."""
    schema.ensure(con, "trips_checked")
    with warehouse.transaction(con):
        warehouse.execute(con, "trips_checked_delete")
        warehouse.execute(con, "trips_checked_insert")
