"""Plotly figures for the offline report: one look, land under maps, and each figure as a div."""

import html
from collections.abc import Callable, Sequence
from functools import cache

import numpy as np
import plotly.graph_objects as go

from tasks.report.coastline import land_rings, resolution_for, source

COLOURS = ("#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b", "#17becf", "#7f7f7f")
LAND = {"fill": "#ece6d6", "line": "#b9ad8f"}
CONFIG = {"displaylogo": False, "responsive": True, "scrollZoom": True}
AXIS = {"showgrid": True, "gridcolor": "#e6e9f0", "zeroline": False, "linecolor": "#c3c8d4"}


@cache
def plotly_js() -> str:
    """Plotly's JavaScript bundle, inlined once into the report (no network)."""
    from plotly.offline import get_plotlyjs

    return get_plotlyjs()


def figure(title: str, x_label: str, y_label: str, height: int = 340) -> go.Figure:
    """An empty figure in the report's look: small, white, legend above the plot."""
    fig = go.Figure()
    fig.update_layout(
        template="none",
        title={"text": title, "font": {"size": 13}, "x": 0.01, "xanchor": "left"},
        height=height,
        margin={"l": 64, "r": 16, "t": 28, "b": 48},
        font={"family": "system-ui, sans-serif", "size": 11, "color": "#1d2330"},
        legend={"orientation": "h", "y": 1.02, "yanchor": "bottom", "x": 0, "font": {"size": 10}},
        hoverlabel={"font": {"size": 11}},
        paper_bgcolor="#fff",
        plot_bgcolor="#fff",
    )
    fig.update_xaxes(title={"text": x_label}, **AXIS)
    fig.update_yaxes(title={"text": y_label}, **AXIS)
    return fig


def colour(i: int) -> str:
    """The i-th series colour."""
    return COLOURS[i % len(COLOURS)]


def to_div(fig: go.Figure, div_id: str) -> str:
    """The figure as its title (HTML, so a long legend never covers it), a `<div>` and its script
    without Plotly's JavaScript (inlined once), and the coastline's source under a map."""
    title = fig.layout.title.text or ""
    fig.update_layout(title=None)
    div = fig.to_html(
        full_html=False,
        include_plotlyjs=False,
        div_id=div_id,
        config=CONFIG,
        default_width="100%",
        default_height=f"{fig.layout.height}px",
    )
    land = [trace.meta for trace in fig.data if trace.name == "land"]
    note = f'<p class="chart-note">{html.escape(land[0])}</p>' if land else ""
    return f'<p class="chart-title">{html.escape(title)}</p>{div}{note}'


def joined(lines: Sequence[np.ndarray]) -> tuple[list, list]:
    """Many polylines [N, 2] as one trace's x and y, separated by gaps (None)."""
    xs: list = []
    ys: list = []
    for line in lines:
        xs += [*line[:, 0].tolist(), None]
        ys += [*line[:, 1].tolist(), None]
    return xs, ys


def add_land(
    fig: go.Figure,
    box: tuple[float, float, float, float],
    to_xy: Callable[[np.ndarray], np.ndarray] = lambda ring: ring,
) -> int:
    """Fill the land inside the lon/lat `box` (`to_xy` maps a ring [N, 2] of lon, lat to the
    plot's x, y), under every other trace; the number of land polygons drawn."""
    rings = [to_xy(ring) for ring in land_rings(*box)]
    if not rings:
        return 0
    xs, ys = joined(rings)
    fig.add_trace(
        go.Scatter(
            x=xs,
            y=ys,
            mode="lines",
            fill="toself",
            fillcolor=LAND["fill"],
            line={"color": LAND["line"], "width": 0.8},
            name="land",
            meta=source(resolution_for(*box)),  # the attribution under the chart
            hoverinfo="skip",
            legendrank=2000,
        )
    )
    return len(rings)


def equal_axes(fig: go.Figure, y_unit_in_x_units: float = 1.0) -> None:
    """One unit of y drawn as long as `y_unit_in_x_units` units of x, through zoom and pan
    (degrees of latitude against longitude: 1 / cos(latitude); metres: 1)."""
    fig.update_yaxes(scaleanchor="x", scaleratio=y_unit_in_x_units, constrain="domain")
    fig.update_xaxes(constrain="domain")  # the plot narrows to keep the ranges, not widens them
