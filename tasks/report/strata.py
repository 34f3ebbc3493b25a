"""The report's skill-by-stratum charts: by observed manoeuvre and by ship-type group."""

import duckdb
import plotly.graph_objects as go

from tasks import warehouse
from tasks.report.figures import colour, figure

STRATA_TITLES = {"manoeuvre": "by observed manoeuvre", "ship_group": "by ship-type group"}


def strata(con: duckdb.DuckDBPyConnection, name: str) -> list[go.Figure]:
    """Skill against the best baseline by manoeuvre and by ship-type group, one chart each."""
    if not all(warehouse.has_relation(con, t) for t in ("fct_strata", "fct_strata_comparisons")):
        return []  # evaluated before strata existed: `vessel-pinn train` scores them
    by_dimension: dict[str, dict[str, list[dict]]] = {}
    for r in warehouse.run_query(con, "report_strata", {}).to_pylist():
        if r["kind"] != "baseline":  # the best baseline is the zero line; the oracle the ceiling
            by_dimension.setdefault(r["dimension"], {}).setdefault(r["label"], []).append(r)
    return [
        _strata_chart(dimension, by_label, name) for dimension, by_label in by_dimension.items()
    ]


def _strata_chart(dimension: str, by_label: dict[str, list[dict]], name: str) -> go.Figure:
    fig = figure(
        f"Skill against the best baseline {STRATA_TITLES[dimension]} (Case 1; 95 % interval "
        f"over vessels where a stratum has ≥ 10): {name}",
        "",
        "skill (%)",
    )
    for i, (label, found) in enumerate(by_label.items()):
        low = [r["skill_low_pct"] for r in found]
        fig.add_trace(
            go.Bar(
                x=[f"{r['stratum']} ({r['vessels']} v)" for r in found],
                y=[r["skill_pct"] for r in found],
                name=label,
                marker={"color": colour(i)},
                error_y={
                    "type": "data",
                    "symmetric": False,
                    "array": [
                        None if v is None else r["skill_high_pct"] - r["skill_pct"]
                        for r, v in zip(found, low, strict=True)
                    ],
                    "arrayminus": [
                        None if v is None else r["skill_pct"] - v
                        for r, v in zip(found, low, strict=True)
                    ],
                },
                customdata=[[r["windows"]] for r in found],
                hovertemplate=label + "<br>%{x}: %{y:+.1f} %, %{customdata[0]:,} windows"
                "<extra></extra>",
            )
        )
    fig.update_layout(barmode="group")
    return fig
