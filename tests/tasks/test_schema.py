"""The warehouse's own tables: created from sql/ddl/, an old warehouse upgraded through
sql/migrations/ once, each migration recorded."""

import duckdb
import pytest

from tasks import schema, warehouse
from tasks.config import load_config
from tasks.inspect.status import status_text
from tasks.repo import REPO_ROOT
from tasks.runs.record import create_run_tables, latest_runs
from tasks.train.grid import expand_grid

OLD_WAREHOUSE = REPO_ROOT / "tests" / "fixtures" / "warehouse_before_migrations.sql"


def _columns(con: duckdb.DuckDBPyConnection, table: str) -> list[str]:
    rows = warehouse.run_query(con, "schema_columns", {"table_name": table}).to_pylist()
    return sorted(row["column_name"] for row in rows)


@pytest.fixture
def old(tmp_path):
    con = warehouse.connect(tmp_path / "old")
    con.execute(OLD_WAREHOUSE.read_text())
    yield con
    con.close()


@pytest.fixture
def fresh(tmp_path):
    con = warehouse.connect(tmp_path / "fresh")
    for table in schema.tables():
        schema.ensure(con, table)
    yield con
    con.close()


def test_a_fresh_warehouse_is_created_current_and_records_every_migration(fresh):
    recorded = warehouse.run_query(fresh, "schema_recorded", {}).column("migration").to_pylist()
    assert recorded == [name for name, *_ in schema.migrations()]
    assert schema.upgrade(fresh) == []


def test_an_old_warehouse_upgrades_to_the_fresh_columns_keeping_its_rows(old, fresh):
    applied = schema.upgrade(old)
    held = {"runs", "run_epochs", "ingest_manifest", "data_versions", "quality_results"}
    held.add("clean_state")
    assert applied == [name for name, table, *_ in schema.migrations() if table in held]
    for table in held:
        assert _columns(old, table) == _columns(fresh, table), table
    run = old.execute("select physics_order, context, seeds, error_log from runs").fetchall()
    assert run == [(2, "none", None, None)]
    files = old.execute("select files from ingest_manifest").fetchall()[0][0]
    assert files == ["archive/month=2024-01/0123456789abcdef0123.parquet"]
    assert old.execute("select unchecked from clean_state").fetchall() == [(None,)]
    assert schema.upgrade(old) == []


def test_the_runs_record_of_an_old_warehouse_reads_after_its_upgrade(old):
    create_run_tables(old)
    (row,) = latest_runs(old).values()
    assert (row["run_id"], row["physics_order"], row["val_ade_m"]) == ("lstm-old", 2, 800.0)


def test_a_migration_names_its_table_and_runs_in_file_order():
    names = [name for name, *_ in schema.migrations()]
    assert names == sorted(names) and len(set(n[:3] for n in names)) == len(names)
    assert {table for _, table, *_ in schema.migrations()} <= set(schema.tables())


def test_status_reads_an_old_warehouse_read_only_before_any_upgrade(tmp_path):
    con = warehouse.connect(tmp_path / "old")
    con.execute(OLD_WAREHOUSE.read_text())
    con.close()
    text = status_text(tmp_path / "old", load_config(None), tmp_path / "build", expand_grid)
    assert "data version: v-old" in text and "configured grid:" in text
    with warehouse.connect(tmp_path / "old", read_only=True) as again:
        assert not warehouse.has_relation(again, "schema_migrations")  # reading changed nothing
