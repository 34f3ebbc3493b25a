"""The report's opening verdict: the best model against the best baseline, one sentence each."""

from typing import Any

import duckdb

BASELINE_NAMES = {
    "stationary": "stationary (the last observed position)",
    "cv": "constant-velocity dead reckoning",
    "ctra": "CTRA dead reckoning (constant turn rate and acceleration)",
}
ORDER_WORDS = {0: "no physics loss", 1: "first-order physics loss", 2: "second-order physics loss"}
VERDICT_SQL = """
with
results as (select * from fct_results where "case" = 'case1'),
models as (select * from results where kind = 'model'),
best as (
    select * from models
    qualify row_number() over (partition by horizon order by val_ade_m, ade_m) = 1
),
beating as (
    select horizon, count(*) filter (where skill_pct > 0) as beating, count(*) as models,
    from models
    group by horizon
)
select best.*, beating.beating, beating.models from best join beating using (horizon)
order by horizon
"""


def _sentence(r: dict[str, Any]) -> str:
    physics = ORDER_WORDS[r["order"]] + (f" (λ {r['lam']:g})" if r["order"] else "")
    baseline = BASELINE_NAMES.get(r["best_baseline"], r["best_baseline"])
    return (
        f"{r['horizon'] * 2} minutes ahead, the best model (chosen on validation) is "
        f"{r['architecture']} {r['size']} with {r['target']} targets and {physics}: ADE "
        f"{r['ade_m']:,.0f} m, FDE {r['fde_m']:,.0f} m on {r['windows']:,} test windows; the best "
        f"baseline, {baseline}, scores ADE {r['best_baseline_ade_m']:,.0f} m, FDE "
        f"{r['best_baseline_fde_m']:,.0f} m: a skill of {r['skill_pct']:+.1f} %."
    )


def _warning(r: dict[str, Any]) -> str | None:
    baseline = BASELINE_NAMES.get(r["best_baseline"], r["best_baseline"])
    if r["beating"] == 0:
        return (
            f"No model beats the best baseline {r['horizon'] * 2} minutes ahead, {baseline}: "
            "every comparison below is between models that a rule with no training outperforms."
        )
    if r["skill_pct"] <= 0:
        return (
            f"The model chosen on validation does not beat {baseline} on the test split; "
            f"{r['beating']} of {r['models']} models do."
        )
    return None


def verdicts(con: duckdb.DuckDBPyConnection) -> list[dict[str, Any]]:
    """Per horizon: the verdict sentence, a warning (or None), and the best model's row."""
    rows = con.sql(VERDICT_SQL).to_arrow_table().to_pylist()
    return [
        {"sentence": _sentence(r), "warning": _warning(r), "row": r}
        for r in rows
        if r["skill_pct"] is not None
    ]
