"""The warehouse's own tables: created from `sql/ddl/`, upgraded once by `sql/migrations/`."""

import re
from datetime import UTC, datetime
from functools import cache

import duckdb

from tasks import warehouse

DDL_DIR = warehouse.SQL_DIR / "ddl"
MIGRATIONS_DIR = warehouse.SQL_DIR / "migrations"
RECORD = "schema_migrations"
_HEADER = re.compile(r"^--\s*(table|only if column):\s*(\S+)\s*$", re.M)
_MIGRATION = re.compile(r"^\d{3}_\w+\.sql$")


class SchemaError(RuntimeError):
    """A table without a DDL file, or a migration file without its `-- table:` header."""


def tables() -> list[str]:
    """Every table `sql/ddl/` defines, by its file's stem."""
    return sorted(path.stem for path in DDL_DIR.glob("*.sql"))


@cache
def migrations() -> tuple[tuple[str, str, str | None, str], ...]:
    """(name, table, the column it needs or None, statement) of each migration file, in order."""
    found = []
    for path in sorted(MIGRATIONS_DIR.glob("*.sql")):
        if not _MIGRATION.match(path.name):
            raise SchemaError(f"{path}: a migration is named NNN_what_it_does.sql")
        text = path.read_text()
        headers = dict(_HEADER.findall(text))
        if headers.get("table") not in tables():
            raise SchemaError(f"{path}: its `-- table: NAME` header names no table of sql/ddl/")
        found.append((path.stem, headers["table"], headers.get("only if column"), text))
    return tuple(found)


def ensure(con: duckdb.DuckDBPyConnection, table: str) -> list[str]:
    """`table` as `sql/ddl/<table>.sql` defines it: created when absent (its migrations then
    recorded as already in it), else upgraded by each migration the warehouse has not recorded;
    returns the migrations applied."""
    if table not in tables():
        raise SchemaError(f"no table {table!r} in sql/ddl/; known: {', '.join(tables())}")
    _create(con, RECORD)
    recorded = _recorded(con)
    pending = [m for m in migrations() if m[1] == table and m[0] not in recorded]
    if _exists(con, table):
        return _apply(con, pending)
    _create(con, table)
    _record(con, [name for name, *_ in pending])
    return []


def upgrade(con: duckdb.DuckDBPyConnection) -> list[str]:
    """Apply, in file order, every migration the warehouse lacks for a table it holds."""
    _create(con, RECORD)
    recorded = _recorded(con)
    held = {table for table in tables() if _exists(con, table)}
    return _apply(con, [m for m in migrations() if m[1] in held and m[0] not in recorded])


def _apply(con: duckdb.DuckDBPyConnection, pending: list[tuple]) -> list[str]:
    """Run and record each migration; one whose `-- only if column:` the table lacks is only
    recorded. A migration is idempotent, so a warehouse from before the record (which has run
    some of them) reruns them harmlessly."""
    applied = []
    for name, table, column, statement in pending:
        if column is None or _has_column(con, table, column):
            con.execute(statement)
            applied.append(name)
    _record(con, [name for name, *_ in pending])
    return applied


def _record(con: duckdb.DuckDBPyConnection, names: list[str]) -> None:
    now = datetime.now(UTC).replace(tzinfo=None)
    for name in names:
        warehouse.execute(con, "schema_migrations_record", {"m": name, "t": now})


def _create(con: duckdb.DuckDBPyConnection, table: str) -> None:
    con.execute((DDL_DIR / f"{table}.sql").read_text())


def _recorded(con: duckdb.DuckDBPyConnection) -> set[str]:
    return {row["migration"] for row in warehouse.run_query(con, "schema_recorded", {}).to_pylist()}


def _exists(con: duckdb.DuckDBPyConnection, table: str) -> bool:
    return bool(warehouse.fetch(con, "schema_table_in_main", {"name": table})[0][0])


def _has_column(con: duckdb.DuckDBPyConnection, table: str, column: str) -> bool:
    rows = warehouse.run_query(con, "schema_columns", {"table_name": table}).to_pylist()
    return column in {row["column_name"] for row in rows}
