"""The report's SVG maps, north up: tracks by split, the prior's cells, one window's tracks."""

import math
from collections.abc import Mapping, Sequence
from html import escape

from tasks.report.plots import COLOURS, PAD, H, W, _legend, _scale


def map_chart(title: str, tracks: Mapping[str, Sequence[Sequence[tuple[float, float]]]]) -> str:
    """Every track as a lon/lat polyline (x scaled by cos of the mid latitude), one colour a key."""
    points = [p for lines in tracks.values() for line in lines for p in line]
    if not points:
        return ""
    lats, lons = [p[0] for p in points], [p[1] for p in points]
    squeeze = math.cos(math.radians((max(lats) + min(lats)) / 2))
    width, height = (max(lons) - min(lons)) * squeeze or 1e-3, (max(lats) - min(lats)) or 1e-3
    unit = min((W - 2 * PAD) / width, (H - 1.5 * PAD) / height)
    x0, y0 = (W - width * unit) / 2, H - PAD / 2 - (H - 1.5 * PAD - height * unit) / 2
    body = _legend(list(tracks))
    for i, lines in enumerate(tracks.values()):
        colour = COLOURS[i % len(COLOURS)]
        for line in lines:
            coords = " ".join(
                f"{x0 + (lon - min(lons)) * squeeze * unit:.1f},{y0 - (lat - min(lats)) * unit:.1f}"
                for lat, lon in line
            )
            body.append(
                f'<polyline points="{coords}" fill="none" stroke="{colour}" stroke-width="1"/>'
            )
    body.append(
        f'<text x="{W - 12}" y="{H - 6}" class="tick" text-anchor="end">lon {min(lons):.2f}…'
        f"{max(lons):.2f}, lat {min(lats):.2f}…{max(lats):.2f}; north up, equal distances</text>"
    )
    return (
        f'<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 {W} {H}" role="img" class="chart">'
        f"<title>{escape(title)}</title>{''.join(body)}</svg>"
    )


def density_map(title: str, cells: Sequence[Mapping[str, float]]) -> str:
    """Cells as dots shaded by log points, each with a tick along its mean velocity."""
    if not cells:
        return ""
    lats, lons = [c["lat"] for c in cells], [c["lon"] for c in cells]
    squeeze = math.cos(math.radians((max(lats) + min(lats)) / 2))
    width, height = (max(lons) - min(lons)) * squeeze or 1e-3, (max(lats) - min(lats)) or 1e-3
    unit = min((W - 2 * PAD) / width, (H - 1.5 * PAD) / height)
    x0, y0 = (W - width * unit) / 2, H - PAD / 2 - (H - 1.5 * PAD - height * unit) / 2
    top = math.log1p(max(c["points"] for c in cells)) or 1.0
    body = []
    for c in cells:
        x, y = x0 + (c["lon"] - min(lons)) * squeeze * unit, y0 - (c["lat"] - min(lats)) * unit
        shade = math.log1p(c["points"]) / top
        speed = math.hypot(c["east_mps"], c["north_mps"]) or 1.0
        dx, dy = 5 * c["east_mps"] / speed, -5 * c["north_mps"] / speed
        body.append(
            f'<circle cx="{x:.1f}" cy="{y:.1f}" r="2" fill="{COLOURS[0]}" '
            f'fill-opacity="{shade:.2f}"/><line x1="{x:.1f}" y1="{y:.1f}" x2="{x + dx:.1f}" '
            f'y2="{y + dy:.1f}" stroke="#1d2330" stroke-opacity="{shade:.2f}" '
            'stroke-width="0.6"/>'
        )
    body.append(
        f'<text x="{W - 12}" y="{H - 6}" class="tick" text-anchor="end">{len(cells):,} busiest '
        "cells; shade: log points; tick: mean velocity; north up, equal distances</text>"
    )
    return (
        f'<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 {W} {H}" role="img" class="chart">'
        f"<title>{escape(title)}</title>{''.join(body)}</svg>"
    )


def _ellipse(sx, sy, series: int, east, north, major, minor, bearing) -> str:  # noqa: ANN001
    colour = COLOURS[series % len(COLOURS)]
    x, y = sx(east), sy(north)
    rx, ry = abs(sx(east + major) - x), abs(sx(east + minor) - x)
    return (
        f'<ellipse cx="{x:.1f}" cy="{y:.1f}" rx="{rx:.1f}" ry="{ry:.1f}" class="region"'
        f' transform="rotate({bearing - 90:.1f} {x:.1f} {y:.1f})" fill="{colour}"'
        f' fill-opacity="0.08" stroke="{colour}" stroke-dasharray="2 2"/>'
    )


def track_chart(
    title: str,
    tracks: Mapping[str, Sequence[tuple[float, float]]],
    ellipses: Sequence[tuple] = (),
) -> str:
    """Tracks of (east, north) metres on equal axes; the origin (last observed point) marked;
    `ellipses` (series index, east, north, semi-major, semi-minor, bearing°): regions drawn."""
    points = [p for track in tracks.values() for p in track]
    points += [(e[1] + s * e[3], e[2] + t * e[3]) for e in ellipses for s, t in ((-1, -1), (1, 1))]
    if not points:
        return ""
    xs, ys = [p[0] for p in points], [p[1] for p in points]
    span = max(max(xs) - min(xs), max(ys) - min(ys)) * 1.08 or 100.0
    cx, cy = (max(xs) + min(xs)) / 2, (max(ys) + min(ys)) / 2
    size = min(W - 2 * PAD, H - 1.5 * PAD)
    sx = _scale(cx - span / 2, cx + span / 2, W / 2 - size / 2, W / 2 + size / 2)
    sy = _scale(cy - span / 2, cy + span / 2, H - PAD, H - PAD - size)
    body = _legend(list(tracks))
    for i, track in enumerate(tracks.values()):
        coords = " ".join(f"{sx(x):.1f},{sy(y):.1f}" for x, y in track)
        dash = ' stroke-dasharray="4 3"' if i > 1 else ""
        body.append(
            f'<polyline points="{coords}" fill="none" stroke="{COLOURS[i % len(COLOURS)]}" stroke-width="2"{dash}/>'
        )
    body += [_ellipse(sx, sy, *e) for e in ellipses]
    body.append(f'<circle cx="{sx(0.0):.1f}" cy="{sy(0.0):.1f}" r="3.5" fill="#1d2330"/>')
    regions = "; dashed ellipses: calibrated 90 % regions at the last step" if ellipses else ""
    body.append(
        f'<text x="{W - 20}" y="{H - 8}" class="tick" text-anchor="end">box side {span:,.0f} m; '
        f"north up, equal axes; dot: last observed position{regions}</text>"
    )
    return f'<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 {W} {H}" role="img" class="chart"><title>{escape(title)}</title>{"".join(body)}</svg>'
