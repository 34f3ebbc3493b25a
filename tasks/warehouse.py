"""The DuckDB warehouse: connections, and running the `sql/` files as tables, views or queries."""

import os
import re
import time
from collections.abc import Iterator, Mapping
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import duckdb
import pyarrow as pa

from tasks.config import WarehouseConfig
from tasks.paths import WAREHOUSE, DataDir
from tasks.repo import REPO_ROOT

SQL_DIR = REPO_ROOT / "sql"
UNREADABLE_PATH_CHARACTERS = "?\\"  # DuckDB 2.0 misreads these in a database file's path
WAREHOUSE_FILE = WAREHOUSE
_PARAM = re.compile(r"\$([a-z_][a-z0-9_]*)")
_MATERIALIZED = re.compile(
    r"^--\s*materialized:\s*(table|view|ephemeral|query|statement)\s*$", re.M
)
PARQUET_OPTIONS = "format parquet, compression zstd, dictionary_size_limit 1"


class StageError(RuntimeError):
    """A SQL stage that cannot run: unknown file, missing parameter, or missing input."""


def require(data_dir: Path) -> Path:
    """The warehouse file of `data_dir`; a StageError, creating nothing, when there is none."""
    path = Path(data_dir) / WAREHOUSE_FILE
    if Path(data_dir).exists() and not Path(data_dir).is_dir():
        raise StageError(f"{data_dir}: the data dir is a file, not a folder")
    if not path.is_file():
        raise StageError(f"{data_dir}: no warehouse here yet; run `vessel-pinn ingest FILE` first")
    return path


def connect(
    data_dir: Path, read_only: bool = False, settings: WarehouseConfig | None = None
) -> duckdb.DuckDBPyConnection:
    """Open the warehouse in `data_dir` (created on first write) within its memory limit."""
    path = Path(data_dir) / WAREHOUSE_FILE
    if Path(data_dir).exists() and not Path(data_dir).is_dir():
        raise StageError(f"{data_dir}: the data dir is a file, not a folder")
    misread = sorted(set(UNREADABLE_PATH_CHARACTERS) & set(str(Path(data_dir).absolute())))
    if misread:
        raise StageError(
            f"{data_dir}: DuckDB cannot open a database under a path with {' or '.join(misread)} "
            "(it reads ? as the start of a URL query and \\ as a separator); choose a data dir "
            "path without them"
        )
    if read_only and not path.exists():
        raise StageError(f"{path}: no warehouse yet; run `vessel-pinn ingest` first")
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise StageError(f"{data_dir}: cannot create the data dir: {exc.strerror or exc}") from exc
    settings = settings or WarehouseConfig()
    temp = str(DataDir(path.parent).tmp)
    options = {"memory_limit": settings.memory_limit, "temp_directory": temp}
    if settings.threads:
        options["threads"] = settings.threads
    con = _connect_waiting(path, read_only, options)
    con.execute("set enable_progress_bar = false")
    # views store paths relative to the data dir, so a copied or moved data dir works as it is
    con.execute("set file_search_path = $p", {"p": str(path.parent.resolve())})
    return con


def _connect_waiting(path: Path, read_only: bool, options: dict) -> duckdb.DuckDBPyConnection:
    """Open the file, waiting up to `VESSEL_PINN_LOCK_WAIT_S` (30) s for another process's lock."""
    from tasks import progress

    wait_s = float(os.environ.get("VESSEL_PINN_LOCK_WAIT_S", "30"))
    deadline, said = time.monotonic() + wait_s, False
    while True:
        try:
            return duckdb.connect(str(path), read_only=read_only, config=options)
        except (duckdb.IOException, duckdb.PermissionException) as exc:
            if "lock" not in str(exc).lower():
                raise _unopenable(path, exc) from exc
            if time.monotonic() >= deadline:
                raise StageError(
                    f"another vessel-pinn process is writing {path.parent} (waited {wait_s:g} s "
                    "for its lock); run this again when it has finished"
                ) from exc
            if not said:
                progress.report(
                    f"waiting up to {wait_s:g} s for another process writing {path.parent}"
                )
                said = True
            time.sleep(0.5)


def _unopenable(path: Path, exc: duckdb.Error) -> StageError:
    """What to say of a warehouse file DuckDB cannot open (not another process's lock)."""
    text = str(exc)
    if "Read-only file system" in text:
        return StageError(
            f"{path.parent}: the data dir is on a read-only file system; ingest, prepare, train "
            "and report write to it (status, sql and predict only read): use a writable copy"
        )
    if "Permission denied" in text:
        return StageError(f"{path}: no permission to open the warehouse for writing")
    return StageError(
        f"{path}: not a readable DuckDB warehouse ({text.removeprefix('IO Error: ')}); it is "
        "damaged or truncated: restore it from a copy, or move it aside and ingest the dumps again"
    )


NOT_STAGES = ("ddl", "migrations")  # the warehouse's own tables and their upgrades: tasks/schema.py


def sql_files() -> dict[str, Path]:
    """Every stage file under `sql/`, by stem (the table it creates)."""
    paths = sorted(SQL_DIR.rglob("*.sql"))
    return {p.stem: p for p in paths if p.relative_to(SQL_DIR).parts[0] not in NOT_STAGES}


def materialization(stem: str) -> str:
    """How a stage is stored: `table` (default), `view`, `ephemeral` (inlined) or `query`."""
    match = _MATERIALIZED.search(_read(stem))
    return match.group(1) if match else "table"


def _read(stem: str) -> str:
    files = sql_files()
    if stem not in files:
        raise StageError(f"no SQL stage named {stem!r}; known: {', '.join(files)}")
    return files[stem].read_text()


def compiled_sql(stem: str) -> str:
    """The stage's select, with every ephemeral stage it names inlined as a CTE."""
    body = _read(stem).strip().rstrip(";")
    inlined = []
    for other in sql_files():
        if (
            other != stem
            and re.search(rf"\b{other}\b", body)
            and materialization(other) == "ephemeral"
        ):
            inlined.append(f"{other} as (\n{compiled_sql(other)}\n)")
    if not inlined:
        return body
    return "with\n" + ",\n".join(inlined) + f"\nselect * from (\n{body}\n)"


def bind_params(stem: str, sql: str, params: Mapping[str, Any]) -> dict[str, Any]:
    """The parameters `sql` names, from `params`; a clear error naming any that is missing."""
    needed = set(_PARAM.findall(sql))
    missing = sorted(needed - set(params))
    if missing:
        raise StageError(f"stage {stem!r} needs parameters {missing}")
    return {name: params[name] for name in needed}


def _build_table(con: duckdb.DuckDBPyConnection, stem: str, params: Mapping[str, Any]) -> int:
    """Create or replace table `stem` from its SQL file; returns its row count."""
    sql = compiled_sql(stem)
    con.execute(f"create or replace table {stem} as\n{sql}", bind_params(stem, sql, params))
    return scalar(con, f"select count(*) from {stem}")


def copy_to_parquet(
    con: duckdb.DuckDBPyConnection, select: str, params: Mapping[str, Any], path: Path
) -> None:
    """Write a select's rows to Parquet, zstd with plain pages: dictionary pages of float columns
    (DuckDB's default) made the trip points twice the size and twice as slow to write."""
    target = sql_literal(str(path))
    con.execute(f"copy (\n{select}\n) to {target} ({PARQUET_OPTIONS})", params)


def write_parquet(
    con: duckdb.DuckDBPyConnection, stem: str, params: Mapping[str, Any], path: Path
) -> None:
    """Write a `query` stage's rows to Parquet (as `copy_to_parquet`)."""
    sql = compiled_sql(stem)
    copy_to_parquet(con, sql, bind_params(stem, sql, params), path)


def run_query(con: duckdb.DuckDBPyConnection, stem: str, params: Mapping[str, Any]) -> pa.Table:
    """Run a `query` stage and return its rows."""
    sql = compiled_sql(stem)
    return con.sql(sql, params=bind_params(stem, sql, params)).to_arrow_table()


def fetch(
    con: duckdb.DuckDBPyConnection, stem: str, params: Mapping[str, Any] | None = None
) -> list[tuple]:
    """Every row of a `query` stage, as tuples."""
    sql = compiled_sql(stem)
    return con.execute(sql, bind_params(stem, sql, params or {})).fetchall()


def execute(
    con: duckdb.DuckDBPyConnection, stem: str, params: Mapping[str, Any] | None = None
) -> duckdb.DuckDBPyConnection:
    """Run a `statement` stage (an insert, delete or update) with its bound parameters."""
    if materialization(stem) != "statement":
        raise StageError(f"stage {stem!r} is {materialization(stem)}, not a statement")
    sql = _read(stem)
    return con.execute(sql, bind_params(stem, sql, params or {}))


def scalar(
    con: duckdb.DuckDBPyConnection, sql: str, params: Mapping[str, Any] | None = None
) -> Any:
    """The single value a query returns (the result is fully consumed, freeing the connection)."""
    return con.execute(sql, params or {}).fetchall()[0][0]


def sql_literal(value: Any) -> str:
    """Render a value as a DuckDB literal, for view definitions, which cannot bind parameters."""
    if isinstance(value, str):
        return "'" + value.replace("'", "''") + "'"
    if isinstance(value, list | tuple):
        return "[" + ", ".join(sql_literal(v) for v in value) + "]"
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int | float):
        return repr(value)
    raise TypeError(f"cannot render {type(value).__name__} as a SQL literal")


def rendered_sql(stem: str, params: Mapping[str, Any]) -> str:
    """The stage's compiled select with its parameters as escaped literals, for a view."""
    sql = compiled_sql(stem)
    bound = bind_params(stem, sql, params)
    return _PARAM.sub(lambda m: sql_literal(bound[m.group(1)]), sql)


def _build_view(con: duckdb.DuckDBPyConnection, stem: str, params: Mapping[str, Any]) -> None:
    """Create or replace view `stem`; its parameters are rendered as escaped literals. A table
    of that name (a stage once stored as one, in a warehouse built before) is dropped first."""
    if fetch(con, "schema_table_in_main", {"name": stem})[0][0]:
        con.execute(f"drop table {stem}")
    con.execute(f"create or replace view {stem} as\n{rendered_sql(stem, params)}")


def build(con: duckdb.DuckDBPyConnection, stem: str, params: Mapping[str, Any]) -> int | None:
    """Materialise `stem` as its file's `-- materialized:` header says: a table (its row count),
    or a view; an ephemeral or query stage has nothing to store and is refused."""
    kind = materialization(stem)
    if kind == "table":
        return _build_table(con, stem, params)
    if kind == "view":
        _build_view(con, stem, params)
        return None
    raise StageError(f"stage {stem!r} is {kind}: it is read with run_query, not built")


_NAME = re.compile(r"^(temp\.)?[a-z_][a-z0-9_]*$")


def drop(con: duckdb.DuckDBPyConnection, name: str, kind: str = "table") -> None:
    """Drop table or view `name` (`temp.` for a temporary one) if it exists."""
    if kind not in ("table", "view") or not _NAME.match(name):
        raise StageError(f"cannot drop {kind} {name!r}: not a table or view name")
    con.execute(f"drop {kind} if exists {name}")


def build_temp(
    con: duckdb.DuckDBPyConnection, stem: str, params: Mapping[str, Any], view_of: str = ""
) -> None:
    """A temporary table `stem` from its SQL file, or (`view_of`) a temporary view so named."""
    if view_of:
        con.execute(f"create or replace temp view {view_of} as\n{rendered_sql(stem, params)}")
        return
    sql = compiled_sql(stem)
    con.execute(f"create or replace temp table {stem} as\n{sql}", bind_params(stem, sql, params))


def relation(
    con: duckdb.DuckDBPyConnection, stem: str, params: Mapping[str, Any]
) -> duckdb.DuckDBPyRelation:
    """A `query` stage as a lazy DuckDB relation (for printing or further reading)."""
    sql = compiled_sql(stem)
    return con.sql(sql, params=bind_params(stem, sql, params))


def has_relation(con: duckdb.DuckDBPyConnection, name: str) -> bool:
    """True when a table or view called `name` exists in the warehouse."""
    return fetch(con, "schema_relations_named", {"name": name})[0][0] > 0


@contextmanager
def transaction(con: duckdb.DuckDBPyConnection) -> Iterator[duckdb.DuckDBPyConnection]:
    """All-or-nothing: commit on success, roll back on any error."""
    con.execute("begin transaction")
    try:
        yield con
    except BaseException:
        con.execute("rollback")
        raise
    con.execute("commit")
