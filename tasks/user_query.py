"""`vessel-pinn sql`: a user's statement checked to only read, on a connection that cannot write."""

import re
from pathlib import Path

import duckdb

from tasks.warehouse import StageError, connect

READ_ONLY_HINT = (
    "`vessel-pinn sql` is read-only: it runs statements that only read (select, with, from, "
    "values, describe, show, summarize, explain)"
)


def check_read_only(query: str) -> None:
    """Refuse, naming it, any statement of `query` that writes or loads anything (COPY … TO,
    EXPORT, ATTACH, INSTALL/LOAD, SET, PRAGMA, CALL, DDL or DML): `vessel-pinn sql` only reads."""
    try:
        statements = duckdb.extract_statements(query)
    except duckdb.Error as exc:
        raise StageError(str(exc)) from exc
    for statement in statements:
        kind = statement.type
        if kind == duckdb.StatementType.EXPLAIN:
            inner = re.sub(r"^\s*explain\s+(analy[sz]e\s+)?", "", statement.query, flags=re.I)
            check_read_only(inner)
        elif kind != duckdb.StatementType.SELECT:
            text = " ".join(statement.query.split())[:60]
            raise StageError(f"refused {kind.name} statement {text!r}: {READ_ONLY_HINT}")


def query_connection(data_dir: Path) -> duckdb.DuckDBPyConnection:
    """The warehouse opened read-only for a user's query: no extension is installed or loaded
    behind its back, and no setting can change."""
    con = connect(data_dir, read_only=True)
    con.execute("set autoinstall_known_extensions = false")
    con.execute("set autoload_known_extensions = false")
    con.execute("set lock_configuration = true")
    return con
