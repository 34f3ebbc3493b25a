"""The report's tables: the paper's Tables 1–7 with paired intervals, data and quality summaries."""

from typing import Any

import duckdb

from tasks import warehouse
from tasks.evaluate.labels import ORDER_NAMES, SEED_MEAN, order_label


def rows(
    con: duckdb.DuckDBPyConnection, stem: str, params: dict | None = None
) -> list[dict[str, Any]]:
    """The rows of the `sql/report/` query `stem` as dicts."""
    return warehouse.run_query(con, stem, params or {}).to_pylist()


def stored_rows(con: duckdb.DuckDBPyConnection, table: str) -> list[dict[str, Any]]:
    """Every row of a table the report built (`sql/report/<table>.sql`), as dicts."""
    return con.table(table).to_arrow_table().to_pylist()


def mark_best(table: list[dict], by_case: bool = False) -> list[dict]:
    """Mark the row with the lowest ADE at each horizon (and case), models and baselines alike."""
    lowest: dict[tuple, float] = {}
    for r in table:
        key = (r["horizon"], r["case"] if by_case else None)
        lowest[key] = min(lowest.get(key, float("inf")), r["ade_m"])
    for r in table:
        key = (r["horizon"], r["case"] if by_case else None)
        r["best"] = r["ade_m"] == lowest[key]
    return table


def _attach(results: list[dict], comparisons: list[dict]) -> None:
    """Give each model row its comparisons, keyed by what it is compared with."""
    index: dict[tuple, dict] = {}
    for c in comparisons:
        key = (c["case"], c["architecture"], c["size"], c["target"], c["context"], c["horizon"])
        key = (*key, c["treatment"])
        index[(*key, c["control"])] = c
    for r in results:
        r["vs_none"] = r["vs_first"] = r["vs_baseline"] = None
        if r["kind"] == "baseline":
            continue
        key = (r["case"], r["architecture"], r["size"], r["target"], r["context"], r["horizon"])
        label = order_label(r["physics_order"], r["kind"])
        r["vs_none"] = index.get((*key, label, "no physics"))
        r["vs_first"] = index.get((*key, label, "first order"))
        r["vs_baseline"] = index.get((*key, label, r["best_baseline"]))


def order_name(r: dict[str, Any]) -> str:
    """A result row's order as the paper's tables name it, `baseline` for a baseline."""
    if r["kind"] == "baseline":
        return "baseline"
    return ORDER_NAMES[r["physics_order"]] + (SEED_MEAN if r["kind"] == "ensemble" else "")


def gather_tables(con: duckdb.DuckDBPyConnection) -> dict[str, Any]:
    """Every results table of the report, as lists of rows, comparisons attached."""
    results = rows(con, "report_results_table")
    for r in results:
        r["order_name"] = order_name(r)
    _attach(results, rows(con, "report_ade_comparisons"))
    case1 = [r for r in results if r["case"] == "case1"]
    models = [r for r in case1 if r["kind"] != "baseline"]
    baselines = [r for r in case1 if r["kind"] == "baseline"]
    by_ade = sorted(case1, key=lambda r: r["ade_m"])
    return {
        "headline": mark_best(
            _copies([r for r in models if r["physics_order"] in (0, 1)] + baselines)
        ),
        "by_horizon": mark_best(_copies(case1)),
        "cases": mark_best(_copies(results), by_case=True),
        "errors": mark_best(_copies(case1)),
        "orders": mark_best(_copies([r for r in models if r["physics_order"] in (1, 2)])),
        "has_second_order": any(r["physics_order"] == 2 for r in models),
        "baselines": mark_best(_copies(by_ade)),
        "reduction": mark_best(_copies([r for r in models if r["physics_order"] > 0])),
    }


def _copies(table: list[dict]) -> list[dict]:
    return [dict(r) for r in table]


def gather_data(con: duckdb.DuckDBPyConnection) -> dict[str, Any]:
    """The data summary and data-quality sections: one summary row per gate, then its checks."""
    gates = rows(con, "report_gates")
    checks = rows(con, "report_gate_checks")
    for gate in gates:
        gate["checks_rows"] = [c for c in checks if c["gate"] == gate["gate"]]
    return {
        "manifest": rows(con, "report_manifest"),
        "counts": rows(con, "report_stage_counts"),
        "splits": rows(con, "report_split_summary"),
        "gates": gates,
    }
