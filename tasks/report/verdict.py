"""The report's opening verdict: the best model against the best baseline, one sentence each."""

from typing import Any

import duckdb

from tasks import warehouse
from tasks.dataset.facts import PreparedFacts, minutes_text
from tasks.evaluate.choice import recorded_choice
from tasks.evaluate.comparisons import ALPHA
from tasks.evaluate.labels import ORDER_WORDS, order_label

BASELINE_NAMES = {
    "stationary": "stationary (the last observed position)",
    "cv": "constant-velocity dead reckoning",
    "ctra": "CTRA dead reckoning (constant turn rate and acceleration)",
    "lanes": "lanes (CV plus the training vessels' mean departure from it where the vessel is)",
}
BASELINE_SHORT = {
    "stationary": "stationary",
    "cv": "constant velocity",
    "ctra": "CTRA",
    "lanes": "lanes",
}


def _minutes(moment: Any) -> str:
    return moment.strftime("%Y-%m-%d %H:%M")


def period_tested(con: duckdb.DuckDBPyConnection, facts: PreparedFacts | None) -> str | None:
    """What the test numbers are about: the test split's first and last time and its vessels,
    and for a time split its months and the partial months it did not test on."""
    if not warehouse.has_relation(con, "fct_segments"):
        return None
    period = warehouse.run_query(con, "report_test_period", {}).to_pylist()[0]
    if not period["segments"]:
        return None
    days = (period["last_ts"] - period["first_ts"]).total_seconds() / 86400
    text = (
        f"Tested on {period['vessels']:,} vessels ({period['segments']:,} segments) from "
        f"{_minutes(period['first_ts'])} to {_minutes(period['last_ts'])} UTC ({days:,.1f} days)"
    )
    months = facts.split_months if facts else None
    if months:
        text += f": the time split's test months {', '.join(months['test'])}"
        text += f", trained on {', '.join(months['train'])}" if months["train"] else ""
    partial = (facts.partial_months or {}) if facts else {}
    left_out = [m for m in (months or {}).get("left_out", []) if m in partial]
    if left_out:
        named = ", ".join(
            f"{m} ({partial[m]:.1%} of the median month's positions)" for m in left_out
        )
        text += f"; not tested on the partial month {named}"
    return text + "."


def targets_text(r: dict[str, Any]) -> str:
    """`residual targets`, or `residual targets and the lanes context` for a model that reads
    the traffic prior."""
    context = r.get("context") or "none"
    return f"{r['target']} targets" + ("" if context == "none" else f" and the {context} context")


def _averaged(r: dict[str, Any]) -> str:
    """`, the mean of its 3 seeds' models` for a seed ensemble, else nothing."""
    return f", the mean of its {r['members']} seeds' models" if r["kind"] == "ensemble" else ""


def _sentence(r: dict[str, Any], step_s: float) -> str:
    if r["kind"] == "baseline":
        return (
            f"{minutes_text(r['horizon'], step_s)} minutes ahead, no model beat the best baseline "
            "clearly on the validation vessels, so the verdict is the baseline itself, "
            f"{BASELINE_NAMES.get(r['architecture'], r['architecture'])}: ADE {r['ade_m']:,.0f} m, "
            f"FDE {r['fde_m']:,.0f} m on {r['windows']:,} test windows."
        )
    physics = ORDER_WORDS[r["physics_order"]] + (f" (λ {r['lam']:g})" if r["physics_order"] else "")
    baseline = BASELINE_NAMES.get(r["best_baseline"], r["best_baseline"])
    return (
        f"{minutes_text(r['horizon'], step_s)} minutes ahead, the best model (chosen on "
        "validation) is "
        f"{r['architecture']} {r['size']} with {targets_text(r)} and {physics}{_averaged(r)}: ADE "
        f"{r['ade_m']:,.0f} m, FDE {r['fde_m']:,.0f} m on {r['windows']:,} test windows; the best "
        f"baseline, {baseline}, scores ADE {r['best_baseline_ade_m']:,.0f} m, FDE "
        f"{r['best_baseline_fde_m']:,.0f} m: a skill of {r['skill_pct']:+.1f} %."
    )


def _warning(r: dict[str, Any], step_s: float) -> str | None:
    baseline = BASELINE_NAMES.get(r["best_baseline"], r["best_baseline"])
    if r["kind"] == "baseline":
        return (
            f"No model beats {baseline} {minutes_text(r['horizon'], step_s)} minutes ahead "
            f"clearly on the validation vessels: use {BASELINE_SHORT.get(r['architecture'])}. "
            f"On test {r['beating']} of {r['models']} models beat it, which validation could not "
            "show; the models are in the tables below."
        )
    if r["beating"] == 0:
        return (
            f"No model beats the best baseline {minutes_text(r['horizon'], step_s)} minutes "
            f"ahead, {baseline}: "
            "every comparison below is between models that a rule with no training outperforms."
        )
    if r["skill_pct"] <= 0:
        return (
            f"The model chosen on validation does not beat {baseline} on the test split; "
            f"{r['beating']} of {r['models']} models do."
        )
    return None


def signed(metres: float) -> str:
    """`+12`, `−3`, `0`: whole metres with a typographic sign."""
    text = f"{metres:+,.0f}"
    return "0" if text in ("+0", "-0") else text.replace("-", "−")


def interval(c: dict[str, Any]) -> str:
    """`−3 m [−9, +2]`: a comparison's mean difference and 95 % interval in metres."""
    return f"{signed(c['mean_diff_m'])} m [{signed(c['ci_low_m'])}, {signed(c['ci_high_m'])}]"


def _against_baseline(con: duckdb.DuckDBPyConnection, r: dict[str, Any]) -> dict | None:
    if not warehouse.has_relation(con, "fct_comparisons"):  # evaluated before comparisons existed
        return None
    params = {"a": r["architecture"], "s": r["size"], "t": r["target"], "h": r["horizon"]}
    params["c"] = r.get("context") or "none"
    params["o"] = order_label(r["physics_order"], r["kind"])
    rows = warehouse.run_query(con, "report_baseline_comparison", params).to_pylist()
    return rows[0] if rows else None


def regions_sentence(con: duckdb.DuckDBPyConnection, r: dict[str, Any], step_s: float) -> str:
    """How the verdict's model and the best baseline's calibrated regions did on test, at the
    horizon's last step; "" without regions."""
    if not warehouse.has_relation(con, "fct_calibration"):
        return ""
    params = {"a": r["architecture"], "s": r["size"], "t": r["target"], "h": r["horizon"]}
    params |= {"c": r.get("context") or "none", "o": r["physics_order"], "b": r["best_baseline"]}
    params["k"] = r["kind"]
    regions = warehouse.run_query(con, "report_verdict_regions", params).to_pylist()
    found = {row["kind"]: row for row in regions}
    model, baseline = found.get(r["kind"]), found.get("baseline")
    if model is None or model["coverage_90"] is None:
        return ""
    text = (
        f"Its calibrated 90 % regions {minutes_text(r['horizon'], step_s)} minutes ahead held "
        f"{100 * model['coverage_90']:.1f} % of the test positions "
        f"({100 * model['coverage_50']:.1f} % in the 50 % regions; 90 % coverage "
        f"{100 * model['low_90']:.1f}–"
        f"{100 * model['high_90']:.1f} % over steps and seeds), mean area "
        f"{model['area_90_km2']:,.2f} km²"
    )
    if baseline is None or r["kind"] == "baseline":
        return text + "."
    return text + (
        f"; the best baseline's held {100 * baseline['coverage_90']:.1f} % with a mean area of "
        f"{baseline['area_90_km2']:,.2f} km²."
    )


def verdicts(con: duckdb.DuckDBPyConnection, step_s: float) -> list[dict[str, Any]]:
    """Per horizon (of `step_s`-second steps): the verdict sentence, a warning (or None), the
    best model's row and its paired comparison with the best baseline."""
    with recorded_choice(con):
        rows = warehouse.run_query(con, "report_verdicts", {}).to_pylist()
    return [
        {"sentence": _sentence(r, step_s), "warning": _warning(r, step_s), "row": r}
        | {"baseline": _against_baseline(con, r), "regions": regions_sentence(con, r, step_s)}
        for r in rows
        if r["skill_pct"] is not None
    ]


def physics_verdicts(con: duckdb.DuckDBPyConnection) -> list[dict[str, Any]]:
    """Per architecture (its size and target chosen on validation): each physics comparison."""
    by_architecture: dict[str, dict[str, Any]] = {}
    if not warehouse.has_relation(con, "fct_comparisons"):
        return []
    for c in warehouse.run_query(con, "report_physics_comparisons", {}).to_pylist():
        entry = by_architecture.setdefault(
            c["architecture"], {"architecture": c["architecture"], "comparisons": []}
        )
        entry |= {k: c[k] for k in ("size", "target", "context", "vessels")}
        entry["comparisons"].append(c)
    return list(by_architecture.values())


def physics_sentence(entry: dict[str, Any]) -> str:
    """One architecture's physics verdicts as a line of text."""
    parts = [
        f"{c['treatment']} vs {c['control']}: {c['verdict']}, {interval(c)}"
        + (" (low power)" if c["low_power"] else "")
        for c in entry["comparisons"]
    ]
    context = "" if entry.get("context", "none") == "none" else f" + {entry['context']}"
    name = f"{entry['architecture']} {entry['size']} {entry['target']}{context}"
    return f"physics, {name}: " + "; ".join(parts)


def unreachable_verdicts(con: duckdb.DuckDBPyConnection) -> list[str]:
    """A warning when the test split is too small for any verdict to pass the Holm correction."""
    if not warehouse.has_relation(con, "fct_comparisons"):
        return []
    family = warehouse.run_query(con, "report_verdict_family", {}).to_pylist()[0]
    vessels, comparisons = family["vessels"], family["comparisons"]  # the region rows: their own
    if not vessels or comparisons * 2.0 / 2**vessels < ALPHA:
        return []
    return [
        f"With {vessels} test vessels the smallest two-sided signed-rank p is "
        f"{2.0 / 2**vessels:.2g}; after the Holm correction over {comparisons} comparisons no "
        "verdict can be better or worse: every verdict here is “no clear difference”."
    ]


def warnings(con: duckdb.DuckDBPyConnection, low_power_vessels: int) -> list[str]:
    """What the reader must know before trusting a number: thin splits, one seed, failed gates."""
    found = []
    thin = warehouse.run_query(con, "report_thin_splits", {"low": low_power_vessels})
    for split, vessels in zip(*thin.to_pydict().values(), strict=True):
        found.append(
            f"The {split} split has {vessels} vessel(s), fewer than {low_power_vessels}: "
            "intervals over vessels are low power (marked †) and a verdict from them is weak."
        )
    found += unreachable_verdicts(con)
    if warehouse.run_query(con, "report_most_seeds", {}).column("seeds")[0].as_py() == 1:
        found.append(
            "One seed only: no interval over seeds is possible; the intervals shown are over "
            "vessels and leave out the spread of training from another seed."
        )
    for gate in warehouse.run_query(con, "report_failed_gates", {}).column("gate").to_pylist():
        found.append(f"The data-quality gate {gate!r} failed: see Data quality below.")
    return found
