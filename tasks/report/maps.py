"""The report's maps (Plotly, land underneath, north up): tracks by split, the prior, windows."""

import math
from pathlib import Path

import duckdb
import numpy as np
import plotly.graph_objects as go
import polars as pl

from models.geodesy import from_local_m, to_local_m
from tasks import warehouse
from tasks.dataset.files import TARGET_STATS_FILE, raw_file
from tasks.dataset.target_stats import load_target_stats
from tasks.report.coastline import padded_box
from tasks.report.figures import add_land, colour, equal_axes, figure, joined
from tasks.report.tables import stored_rows
from tasks.runs.regions import REGION_COLUMNS, ellipse_axes, ellipse_outline

SPLIT_ORDER = ("train", "validation", "test")
MAP_HEIGHT = 460


def _lon_lat_map(title: str, lons: np.ndarray, lats: np.ndarray) -> go.Figure:
    """A lon/lat figure with the land of the points' box, true shape at their mid latitude."""
    fig = figure(title, "longitude (°)", "latitude (°)", height=MAP_HEIGHT)
    box = padded_box(lons, lats)
    add_land(fig, padded_box(lons, lats, 0.6))  # land beyond the view, for panning out
    fig.update_xaxes(range=[box[0], box[2]])
    fig.update_yaxes(range=[box[1], box[3]])
    equal_axes(fig, 1.0 / math.cos(math.radians((box[1] + box[3]) / 2)))
    return fig


def track_map(con: duckdb.DuckDBPyConnection, max_points: int) -> go.Figure | None:
    """Every segment's interpolated track, coloured by split."""
    lines: dict[str, dict[int, list]] = {s: {} for s in SPLIT_ORDER}
    points = warehouse.run_query(con, "report_segment_tracks", {"max_points": max_points})
    for r in points.to_pylist():
        lines.setdefault(r["split"], {}).setdefault(r["segment_id"], []).append(
            (r["lon"], r["lat"])
        )
    tracks = {split: by_segment for split, by_segment in lines.items() if by_segment}
    if not tracks:
        return None
    every = np.array([p for by in tracks.values() for line in by.values() for p in line])
    fig = _lon_lat_map("Every segment's track, coloured by split", every[:, 0], every[:, 1])
    for i, (split, by_segment) in enumerate(tracks.items()):
        xs, ys = joined([np.array(line) for line in by_segment.values()])
        ids = [sid for sid, line in by_segment.items() for _ in [*line, None]]
        fig.add_trace(
            go.Scatter(
                x=xs,
                y=ys,
                mode="lines",
                name=split,
                line={"color": colour(i), "width": 1},
                customdata=ids,
                hovertemplate=f"{split} segment %{{customdata}}<br>%{{y:.4f}}°, %{{x:.4f}}°"
                "<extra></extra>",
            )
        )
    return fig


def prior_map(con: duckdb.DuckDBPyConnection, max_cells: int) -> go.Figure | None:
    """The traffic prior: where the training vessels sailed, and which way."""
    if not warehouse.has_relation(con, "fct_traffic_cells"):
        return None
    cells = warehouse.run_query(con, "report_traffic_cells", {"max_cells": max_cells}).to_pylist()
    if not cells:
        return None
    lons, lats = np.array([c["lon"] for c in cells]), np.array([c["lat"] for c in cells])
    title = (
        f"The traffic prior (training vessels only): the {len(cells):,} busiest cells, shade "
        "log points, arrow their mean heading"
    )
    fig = _lon_lat_map(title, lons, lats)
    heading = [math.degrees(math.atan2(c["east_mps"], c["north_mps"])) % 360 for c in cells]
    speed = [math.hypot(c["east_mps"], c["north_mps"]) for c in cells]
    fig.add_trace(
        go.Scatter(
            x=lons,
            y=lats,
            mode="markers",
            name="cells",
            marker={
                "symbol": "arrow",
                "size": 8,
                "angle": heading,
                "color": [math.log1p(c["points"]) for c in cells],
                "colorscale": "Blues",
                "cmin": 0,
                "line": {"width": 0},
            },
            customdata=[[c["points"], h, s] for c, h, s in zip(cells, heading, speed, strict=True)],
            hovertemplate="%{customdata[0]:,} points<br>heading %{customdata[1]:.0f}°, "
            "%{customdata[2]:.1f} m/s<extra></extra>",
        )
    )
    return fig


def tracks(con: duckdb.DuckDBPyConnection, prepared: Path | None, name: str) -> list[go.Figure]:
    """Observed history, true future and predictions, in metres from the last observed point,
    each prediction's calibrated 90 % region at its last step, the land underneath."""
    if prepared is None or not (prepared / TARGET_STATS_FILE).exists():
        return []
    input_steps = load_target_stats(prepared).input_steps
    raw = np.load(prepared / raw_file("test"), mmap_mode="r")
    by_window: dict[int, dict[str, list]] = {}
    starts: dict[int, int] = {}
    last_regions: dict[int, dict[str, dict]] = {}
    for r in stored_rows(con, "report_tracks"):
        starts[r["window_id"]] = r["start_idx"]
        by_window.setdefault(r["window_id"], {}).setdefault(r["series"], []).append(
            (r["lat"], r["lon"])
        )
        if r.get("r90") is not None:  # the last step's region is the one drawn
            last_regions.setdefault(r["window_id"], {})[r["series"]] = r
    charts = []
    for window_id, series in by_window.items():
        history = np.asarray(raw[starts[window_id] : starts[window_id] + input_steps, :2])
        shown = {"observed history": history} | {
            label: np.vstack([history[-1], points]) for label, points in series.items()
        }
        title = f"Test window {window_id}: {name}"
        charts.append(_window_chart(title, shown, last_regions.get(window_id, {})))
    return charts


def _window_chart(title: str, shown: dict[str, np.ndarray], regions: dict[str, dict]) -> go.Figure:
    """One window's series [N, 2] of (lat, lon), drawn in metres from the last observed point."""
    origin = shown["observed history"][-1]
    fig = figure(title, "metres east", "metres north", height=MAP_HEIGHT)
    metres = {label: _metres(points, origin) for label, points in shown.items()}
    outlines = {label: _outline(r, origin) for label, r in regions.items()}
    models = [label for label in outlines if not label.startswith("baseline")]
    shown = (models or list(outlines) or [None])[0]
    every = np.vstack(list(metres.values()))  # [M, 2] east, north; regions may reach beyond
    half = max(np.ptp(every[:, 0]), np.ptp(every[:, 1]), 100.0) * 0.6
    centre = (every.max(0) + every.min(0)) / 2
    lats, lons = from_local_m(
        np.array([centre[1] - half, centre[1] + half]),
        np.array([centre[0] - half, centre[0] + half]),
        origin[0],
        origin[1],
    )
    add_land(fig, padded_box(lons, lats, 0.5), lambda ring: _metres(ring[:, ::-1], origin))
    for i, (label, points) in enumerate(metres.items()):
        fig.add_trace(
            go.Scatter(
                x=points[:, 0],
                y=points[:, 1],
                mode="lines+markers",
                name=label,
                marker={"size": 4},
                line={"color": colour(i), "width": 2, "dash": "dash" if i > 1 else "solid"},
                hovertemplate=label + "<br>%{x:,.0f} m east, %{y:,.0f} m north<extra></extra>",
            )
        )
        if label in outlines:  # the first model's region shown, the others a click away
            fig.add_trace(_region_trace(label, outlines[label], colour(i), label == shown))
    fig.add_trace(_origin_trace())
    fig.update_xaxes(range=[centre[0] - half, centre[0] + half])
    fig.update_yaxes(range=[centre[1] - half, centre[1] + half])
    equal_axes(fig)
    return fig


def _metres(lat_lon: np.ndarray, origin: np.ndarray) -> np.ndarray:
    """Points [N, 2] of (lat, lon) as [N, 2] (east, north) metres from `origin` (lat, lon)."""
    north, east = to_local_m(lat_lon[:, 0], lat_lon[:, 1], origin[0], origin[1])
    return np.column_stack([east, north])


def _outline(r: dict, origin: np.ndarray) -> np.ndarray:
    """The 90 % region of a prediction row as an outline [N, 2] in metres from `origin`."""
    major, minor, bearing = ellipse_axes(pl.DataFrame([{k: r[k] for k in REGION_COLUMNS}])).row(0)
    centre = _metres(np.array([[r["lat"], r["lon"]]]), origin)[0]
    return ellipse_outline(centre[0], centre[1], major, minor, bearing)


def _region_trace(label: str, outline: np.ndarray, hue: str, visible: bool) -> go.Scatter:
    return go.Scatter(
        x=outline[:, 0],
        y=outline[:, 1],
        mode="lines",
        fill="toself",
        fillcolor=hue,
        opacity=0.15,
        visible=True if visible else "legendonly",
        line={"color": hue, "width": 1, "dash": "dot"},
        name=f"{label}: 90 % region",
        hoverinfo="name",
    )


def _origin_trace() -> go.Scatter:
    return go.Scatter(
        x=[0.0],
        y=[0.0],
        mode="markers",
        marker={"size": 9, "color": "#1d2330"},
        name="last observed position",
        hoverinfo="name",
    )
