"""Small self-contained SVG charts for the offline report: lines, boxes, bars and tracks."""

import math
from collections.abc import Mapping, Sequence
from html import escape

W, H, PAD = 560, 300, 48
COLOURS = ("#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b", "#17becf", "#7f7f7f")


def _scale(lo: float, hi: float, a: float, b: float):  # noqa: ANN202
    span = (hi - lo) or 1.0
    return lambda v: a + (v - lo) / span * (b - a)


def _tick(value: float) -> str:
    return f"{value:,.0f}" if abs(value) >= 100 else f"{value:.3g}"


def _ticks(lo: float, hi: float, n: int = 5) -> list[float]:
    return [lo + (hi - lo) * i / (n - 1) for i in range(n)]


def _frame(
    title: str,
    x_label: str,
    y_label: str,
    body: list[str],
    y_range: tuple[float, float],
    top: float = PAD / 2,
) -> str:
    sy = _scale(*y_range, H - PAD, top)
    grid = [
        f'<line x1="{PAD}" x2="{W - 10}" y1="{sy(t):.1f}" y2="{sy(t):.1f}" class="grid"/>'
        f'<text x="{PAD - 4}" y="{sy(t) + 4:.1f}" class="tick" text-anchor="end">{_tick(t)}</text>'
        for t in _ticks(*y_range)
    ]
    return (
        f'<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 {W} {H}" role="img" class="chart">'
        f"<title>{escape(title)}</title>{''.join(grid)}{''.join(body)}"
        f'<text x="{W / 2}" y="{H - 6}" class="label" text-anchor="middle">{escape(x_label)}</text>'
        f'<text x="12" y="{H / 2}" class="label" transform="rotate(-90 12 {H / 2})" text-anchor="middle">'
        f"{escape(y_label)}</text></svg>"
    )


def _legend_layout(labels: Sequence[str]) -> list[tuple[float, float]]:
    """Where each label's swatch goes: along the top, wrapped into rows that fit the width."""
    places, x, y = [], PAD + 8, 6
    for label in labels:
        width = 22 + 6 * len(label)
        if x + width > W - 10 and x > PAD + 8:
            x, y = PAD + 8, y + 13
        places.append((x, y))
        x += width
    return places


def _legend_top(labels: Sequence[str]) -> float:
    """Where the plot area starts below a legend of these labels."""
    rows = len({y for _, y in _legend_layout(labels)})
    return PAD / 2 + 13 * max(rows - 1, 0)


def _legend(labels: Sequence[str]) -> list[str]:
    """Swatches and labels along the top."""
    return [
        f'<rect x="{x}" y="{y}" width="10" height="10" fill="{COLOURS[i % len(COLOURS)]}"/>'
        f'<text x="{x + 14}" y="{y + 9}" class="tick">{escape(label)}</text>'
        for i, (label, (x, y)) in enumerate(zip(labels, _legend_layout(labels), strict=True))
    ]


def line_chart(
    title: str,
    series: Mapping[str, tuple[Sequence[float], Sequence[float]]],
    x_label: str,
    y_label: str,
    log_x: bool = False,
    from_zero: bool = True,
) -> str:
    """One polyline with markers per series; `log_x` for λ sweeps; `from_zero`: y axis from 0."""
    fx = (lambda v: math.log10(v)) if log_x else (lambda v: v)
    xs = [fx(x) for xv, _ in series.values() for x in xv]
    ys = [y for _, yv in series.values() for y in yv]
    if not xs:
        return ""
    sx = _scale(min(xs), max(xs), PAD + 10, W - 20)
    spread = (max(ys) - min(ys)) or abs(max(ys)) * 0.05 or 1.0
    low = min(0.0, min(ys)) if from_zero else min(ys) - spread * 0.1
    y_range = (low, max(ys) + spread * (0.05 if from_zero else 0.1))
    top = _legend_top(list(series))
    sy = _scale(*y_range, H - PAD, top)
    body = _legend(list(series))
    for i, (xv, yv) in enumerate(series.values()):
        colour = COLOURS[i % len(COLOURS)]
        points = " ".join(f"{sx(fx(x)):.1f},{sy(y):.1f}" for x, y in zip(xv, yv, strict=True))
        body.append(f'<polyline points="{points}" fill="none" stroke="{colour}" stroke-width="2"/>')
        body += [
            f'<circle cx="{sx(fx(x)):.1f}" cy="{sy(y):.1f}" r="3" fill="{colour}"/>'
            for x, y in zip(xv, yv, strict=True)
        ]
    for x in sorted(set(x for xv, _ in series.values() for x in xv)):
        body.append(
            f'<text x="{sx(fx(x)):.1f}" y="{H - PAD + 14}" class="tick" text-anchor="middle">{x:g}</text>'
        )
    return _frame(title, x_label, y_label, body, y_range, top)


def _quantile(values: Sequence[float], q: float) -> float:
    ordered = sorted(values)
    pos = (len(ordered) - 1) * q
    lo, hi = math.floor(pos), math.ceil(pos)
    return ordered[lo] + (ordered[hi] - ordered[lo]) * (pos - lo)


def _box(cx: float, half: float, values: Sequence[float], sy, colour: str) -> list[str]:  # noqa: ANN001
    q05, q25, q50, q75, q95 = (_quantile(values, q) for q in (0.05, 0.25, 0.5, 0.75, 0.95))
    mean = sum(values) / len(values)
    return [
        f'<line x1="{cx:.1f}" x2="{cx:.1f}" y1="{sy(q05):.1f}" y2="{sy(q95):.1f}" stroke="{colour}"/>',
        f'<rect x="{cx - half:.1f}" y="{sy(q75):.1f}" width="{2 * half:.1f}" '
        f'height="{sy(q25) - sy(q75):.1f}" fill="{colour}" fill-opacity="0.25" stroke="{colour}"/>',
        f'<line x1="{cx - half:.1f}" x2="{cx + half:.1f}" y1="{sy(q50):.1f}" y2="{sy(q50):.1f}" '
        f'stroke="{colour}" stroke-width="2"/>',
        f'<circle cx="{cx:.1f}" cy="{sy(mean):.1f}" r="2.5" fill="{colour}"/>',
    ]


def box_chart(title: str, groups: Mapping[str, Mapping[str, Sequence[float]]], y_label: str) -> str:
    """Boxes (quartiles), whiskers (5th–95th percentile) and means, side by side per group.

    `groups` maps a group (an architecture) to its series (physics orders, or baselines); a
    series keeps one colour across groups and is named in the legend.
    """
    boxes = {g: {k: v for k, v in inner.items() if len(v)} for g, inner in groups.items()}
    boxes = {g: inner for g, inner in boxes.items() if inner}
    if not boxes:
        return ""
    series = list(dict.fromkeys(k for inner in boxes.values() for k in inner))
    top = max(_quantile(v, 0.95) for inner in boxes.values() for v in inner.values()) * 1.05
    legend_top = _legend_top(series)
    sy = _scale(0.0, top, H - PAD, legend_top)
    slots = sum(len(inner) for inner in boxes.values()) + len(boxes) - 1  # a gap between groups
    step, slot, body = (W - PAD - 20) / slots, 0, _legend(series)
    for group, inner in boxes.items():
        first = slot
        for name, values in inner.items():
            colour = COLOURS[series.index(name) % len(COLOURS)]
            body += _box(PAD + step * (slot + 0.5), min(18.0, step * 0.4), values, sy, colour)
            slot += 1
        centre = PAD + step * (first + slot) / 2
        body.append(
            f'<text x="{centre:.1f}" y="{H - PAD + 14}" class="tick" text-anchor="middle">'
            f"{escape(group)}</text>"
        )
        slot += 1
    return _frame(title, "", y_label, body, (0.0, top), legend_top)


VERDICT_COLOURS = {"better": "#2ca02c", "worse": "#d62728", "no clear difference": "#555"}


def forest_chart(title: str, rows: Sequence[Mapping], x_label: str) -> str:
    """Mean difference and 95 % interval per row (`label, mean, low, high, verdict`), zero marked."""
    if not rows:
        return ""
    left, height = 210, 44 + 22 * len(rows)
    values = [v for r in rows for v in (r["low"], r["high"], 0.0)]
    lo, hi = min(values), max(values)
    pad = (hi - lo) * 0.08 or 1.0
    sx = _scale(lo - pad, hi + pad, left, W - 16)
    body = [
        f'<line x1="{sx(0.0):.1f}" x2="{sx(0.0):.1f}" y1="8" y2="{height - 30}" class="zero"/>',
        f'<text x="{sx(0.0):.1f}" y="{height - 18}" class="tick" text-anchor="middle">0</text>',
        f'<text x="{(left + W) / 2:.1f}" y="{height - 4}" class="label" text-anchor="middle">'
        f"{escape(x_label)}</text>",
    ]
    for tick in (lo - pad / 2, hi + pad / 2):
        body.append(
            f'<text x="{sx(tick):.1f}" y="{height - 18}" class="tick" text-anchor="middle">'
            f"{tick:+,.0f}".replace("-", "−")
            + "</text>"
        )
    for i, r in enumerate(rows):
        y, colour = 20 + 22 * i, VERDICT_COLOURS.get(r["verdict"], "#555")
        body += [
            f'<text x="{left - 8}" y="{y + 4}" class="tick" text-anchor="end">'
            f"{escape(r['label'])}</text>",
            f'<line x1="{sx(r["low"]):.1f}" x2="{sx(r["high"]):.1f}" y1="{y}" y2="{y}" '
            f'stroke="{colour}" stroke-width="2"/>',
            f'<rect x="{sx(r["mean"]) - 4:.1f}" y="{y - 4}" width="8" height="8" fill="{colour}">'
            f"<title>{escape(r['verdict'])}</title></rect>",
        ]
    return (
        f'<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 {W} {height}" role="img" '
        f'class="chart"><title>{escape(title)}</title>{"".join(body)}</svg>'
    )


def bar_chart(title: str, values: Mapping[str, float], y_label: str) -> str:
    """One bar per label."""
    if not values:
        return ""
    top = max(values.values()) * 1.1 or 1.0
    sy, step, body = _scale(0.0, top, H - PAD, PAD / 2), (W - PAD - 20) / len(values), []
    for i, (label, value) in enumerate(values.items()):
        x = PAD + step * i + step * 0.2
        body += [
            f'<rect x="{x:.1f}" y="{sy(value):.1f}" width="{step * 0.6:.1f}" height="{sy(0) - sy(value):.1f}" '
            f'fill="{COLOURS[i % len(COLOURS)]}"/>',
            f'<text x="{x + step * 0.3:.1f}" y="{H - PAD + 14}" class="tick" text-anchor="middle">{escape(label)}</text>',
        ]
    return _frame(title, "", y_label, body, (0.0, top))


def _whisker(x: float, y_low: float, y_high: float) -> str:
    return (
        f'<line x1="{x:.1f}" x2="{x:.1f}" y1="{y_low:.1f}" y2="{y_high:.1f}" stroke="#1d2330" '
        'class="whisker"/>'
    )


def grouped_bar_chart(
    title: str,
    groups: Mapping[str, Mapping[str, float]],
    y_label: str,
    whiskers: Mapping[tuple[str, str], tuple[float, float]] | None = None,
) -> str:
    """One group of bars per key of `groups`, one colour per series, a line at zero; `whiskers`
    (group, series) → (low, high) draws an interval on a bar."""
    whiskers = whiskers or {}
    series = list(dict.fromkeys(name for bars in groups.values() for name in bars))
    values = [v for bars in groups.values() for v in bars.values()]
    values += [v for pair in whiskers.values() for v in pair]
    if not values:
        return ""
    lo, hi = min(0.0, *values), max(0.0, *values)
    pad = (hi - lo) * 0.1 or 1.0
    sy = _scale(lo - pad, hi + pad, H - PAD, PAD / 2 + _legend_top(series))
    step = (W - PAD - 20) / len(groups)
    width, body = step * 0.8 / len(series), _legend(series)
    for g, (group, bars) in enumerate(groups.items()):
        for name in (n for n in series if n in bars):
            x = PAD + step * g + step * 0.1 + width * series.index(name)
            top, bottom = sy(max(bars[name], 0.0)), sy(min(bars[name], 0.0))
            body.append(
                f'<rect x="{x:.1f}" y="{top:.1f}" width="{width:.1f}" height="{bottom - top:.1f}" '
                f'fill="{COLOURS[series.index(name) % len(COLOURS)]}"><title>{escape(name)}: '
                f"{bars[name]:+.1f}</title></rect>"
            )
            if (group, name) in whiskers:
                body.append(_whisker(x + width / 2, *map(sy, whiskers[group, name])))
        body.append(
            f'<text x="{PAD + step * (g + 0.5):.1f}" y="{H - PAD + 14}" class="tick" '
            f'text-anchor="middle">{escape(group)}</text>'
        )
    zero = sy(0.0)
    body.append(
        f'<line x1="{PAD}" x2="{W - 20}" y1="{zero:.1f}" y2="{zero:.1f}" stroke="#1d2330"/>'
    )
    return _frame(title, "", y_label, body, (lo - pad, hi + pad))
