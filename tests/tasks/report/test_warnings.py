"""The report's warnings, read from the marts by `sql/report/` queries: thin splits, one seed,
a failed gate, and a test split too small for any verdict."""

import duckdb
import pytest

from tasks.report.verdict import warnings


@pytest.fixture
def marts():
    con = duckdb.connect()
    con.sql(
        "select * from (values ('train', 40), ('validation', 9), ('test', 5)) as s(split, vessels)"
    ).create("fct_split_summary")
    con.sql("select 'model' as kind, 1 as seeds union all select 'baseline', 3").create(
        "fct_results"
    )
    con.sql(
        "select * from (values ('stg_positions', true), ('fct_windows', false), "
        "('fct_windows', true)) as q(gate, success)"
    ).create("quality_results")
    con.sql(
        "select * from (values ('ade', 5), ('fde', 5), ('ade', 5)) as c(metric, vessels)"
    ).create("fct_comparisons")
    yield con
    con.close()


def test_every_warning_a_reader_needs_before_a_number(marts):
    found = warnings(marts, low_power_vessels=10)
    assert [w.split(" ")[1] for w in found[:2]] == ["test", "validation"]  # thinnest first
    assert "5 test vessels" in found[2] and "3 comparisons" in found[2]
    assert found[3].startswith("One seed only")
    assert found[4] == "The data-quality gate 'fct_windows' failed: see Data quality below."
    assert len(found) == 5


def test_no_warning_where_splits_seeds_gates_and_vessels_suffice(marts):
    marts.execute("update fct_results set seeds = 3")
    marts.execute("update quality_results set success = true")
    marts.execute("update fct_comparisons set vessels = 60")
    assert warnings(marts, low_power_vessels=5) == []
