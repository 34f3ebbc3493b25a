"""The report's first screen: the headline card, the rows of its skill chart, the physics matrix."""

from typing import Any

import duckdb

from tasks.dataset.facts import minutes_text
from tasks.evaluate.labels import order_label
from tasks.report.tables import rows
from tasks.report.verdict import BASELINE_SHORT, interval, physics_verdicts, verdicts

SKILL_ROWS = 12  # the skill chart's models; every one is in Table 6


def _context(r: dict[str, Any]) -> str:
    """` + lanes` for a model given context inputs, else nothing."""
    return "" if (r.get("context") or "none") == "none" else f" + {r['context']}"


def run_label(r: dict[str, Any]) -> str:
    """`lstm basic offset, second order λ 0.1`: a result row's model, as the first screen names
    it (a baseline verdict: `lanes (the best baseline)`)."""
    if r["kind"] == "baseline":
        return f"{BASELINE_SHORT.get(r['architecture'], r['architecture'])} (the best baseline)"
    order = order_label(r["physics_order"], r["kind"])
    lam = f" λ {r['lam']:g}" if r["physics_order"] else ""
    return f"{r['architecture']} {r['size']} {r['target']}{_context(r)}, {order}{lam}"


def _skill_interval(v: dict[str, Any]) -> tuple[float, float] | None:
    """The vessel interval of the model − baseline ADE difference, as skill (%)."""
    c, base = v["baseline"], v["row"]["best_baseline_ade_m"]
    if c is None or not base:
        return None
    return -100 * c["ci_high_m"] / base, -100 * c["ci_low_m"] / base


def headline_card(con: duckdb.DuckDBPyConnection, step_s: float) -> dict[str, Any] | None:
    """At the longest horizon: the best model (chosen on validation), its skill against the best
    baseline with the vessel interval, every baseline's ADE, and the other horizons' skill."""
    found = verdicts(con, step_s)
    if not found:
        return None
    v = found[-1]
    r = v["row"]
    results = rows(con, "report_results_at_horizon", {"h": r["horizon"]})
    minutes = minutes_text(r["horizon"], step_s)
    label = f"Best model, {minutes} minutes ahead (chosen on validation)"
    if r["kind"] == "baseline":
        label = f"Verdict, {minutes} minutes ahead: no model beat the best baseline on validation"
    return {
        "minutes": minutes,
        "label": label,
        "model": run_label(r),
        "row": r,
        "skill_interval": _skill_interval(v),
        "comparison": v["baseline"],
        "baseline": BASELINE_SHORT.get(r["best_baseline"], r["best_baseline"]),
        "baselines": [
            {"name": BASELINE_SHORT.get(b["architecture"], b["architecture"]), "ade_m": b["ade_m"]}
            for b in sorted(
                (b for b in results if b["kind"] == "baseline"), key=lambda b: b["ade_m"]
            )
        ],
        "other_horizons": [
            {
                "minutes": minutes_text(o["row"]["horizon"], step_s),
                "skill_pct": o["row"]["skill_pct"],
            }
            for o in found[:-1]
        ],
        "results": [b for b in results if b["kind"] == "baseline"]
        + [m for m in results if m["kind"] != "baseline"][:SKILL_ROWS],
    }


def physics_matrix(con: duckdb.DuckDBPyConnection) -> dict[str, Any]:
    """The physics verdicts as architecture × comparison cells (Δ m [interval], verdict)."""
    entries = physics_verdicts(con)
    columns = list(
        dict.fromkeys(
            f"{c['treatment']} − {c['control']}" for e in entries for c in e["comparisons"]
        )
    )
    table = []
    for e in entries:
        cells = {f"{c['treatment']} − {c['control']}": c for c in e["comparisons"]}
        table.append(
            {
                "name": f"{e['architecture']} {e['size']} {e['target']}{_context(e)}",
                "cells": [
                    None if col not in cells else cells[col] | {"text": interval(cells[col])}
                    for col in columns
                ],
            }
        )
    return {"columns": columns, "rows": table}


def short_warning(text: str) -> tuple[str, str]:
    """A warning as (its first clause, the rest), to show the first and fold the rest."""
    cuts = [i for i in (text.find(": "), text.find("; ")) if i > 0]
    if not cuts:
        return text, ""
    cut = min(cuts)
    return text[:cut], text[cut + 2 :]
