"""Benchmark the two offline charting stacks the report could use: Plotly and Vega-Altair.

Draws the same two charts with each — the first screen's skill bars (12 models, 4 baselines as
reference lines) and a track map (`--points` positions on `--tracks` tracks, the report's
default budget, on the GSHHG land of New York Harbor) — into one self-contained HTML file per
library (Plotly's bundle inlined; Vega, Vega-Lite and Vega-Embed inlined from
`vl-convert-python`), then prints the file size, the Python build time and the time Chromium
takes from navigation to every chart drawn (median of `--repeats`, headless, network off).
Ratios are Altair / Plotly in the same run. Needs the bench extra (`make bench`) and chromium.
"""

import argparse
import json
import math
import re
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

BOX = (-74.35, 40.45, -73.85, 40.85)  # New York Harbor, the demo's sample
DONE = """<script>
(function wait() {
  const drawn = document.querySelectorAll(SELECTOR).length;
  if (drawn >= CHARTS) { document.body.dataset.rendered = performance.now().toFixed(1); }
  else { setTimeout(wait, 5); }
})();
</script>"""


def sample(points: int, tracks: int, seed: int = 0) -> tuple[list[dict], np.ndarray]:
    """Skill rows of 12 models and 4 baselines; random-walk tracks [points, 3] (id, lon, lat)."""
    rng = np.random.default_rng(seed)
    rows = [{"name": f"model {i}", "skill": float(s)} for i, s in enumerate(rng.normal(20, 8, 12))]
    rows += [{"name": b, "skill": float(s)} for b, s in zip("ABCD", (-90, -55, -5, 0), strict=True)]
    ids = np.repeat(np.arange(tracks), points // tracks)
    steps = rng.normal(0, 4e-4, (len(ids), 2)).cumsum(0)
    start = rng.uniform(BOX[:2], BOX[2:], (tracks, 2))[ids]
    lonlat = start + steps - steps[np.r_[0, np.flatnonzero(np.diff(ids)) + 1]][ids]
    return rows, np.column_stack([ids, lonlat])


def plotly_page(rows: list[dict], track: np.ndarray) -> str:
    """The two charts through the report's own Plotly helpers, plotly.js inlined once."""
    import plotly.graph_objects as go

    from tasks.report.figures import add_land, equal_axes, figure, joined, plotly_js, to_div

    skill = figure("Skill", "skill (%)", "", height=380)
    models = [r for r in rows if r["name"].startswith("model")]
    skill.add_trace(go.Bar(x=[r["skill"] for r in models], y=[r["name"] for r in models]))
    skill.update_traces(orientation="h")
    for r in rows[len(models) :]:
        skill.add_vline(x=r["skill"], line={"dash": "dot"}, annotation={"text": r["name"]})
    track_map = figure("Tracks", "longitude (°)", "latitude (°)", height=460)
    add_land(track_map, BOX)
    lines = [track[track[:, 0] == i, 1:] for i in np.unique(track[:, 0])]
    xs, ys = joined(lines)
    track_map.add_trace(go.Scatter(x=xs, y=ys, mode="lines", name="tracks"))
    equal_axes(track_map, 1.0 / math.cos(math.radians((BOX[1] + BOX[3]) / 2)))
    divs = to_div(skill, "skill") + to_div(track_map, "map")
    return f"<html><head><meta charset='utf-8'><script>{plotly_js()}</script></head><body>{divs}"


def altair_page(rows: list[dict], track: np.ndarray) -> str:
    """The same two charts in Vega-Altair (land as geoshapes), Vega's JavaScript inlined."""
    import altair as alt
    import pandas as pd

    from tasks.report.coastline import land_rings

    alt.data_transformers.disable_max_rows()  # the report inlines all its points, as Plotly does
    models = pd.DataFrame([r for r in rows if r["name"].startswith("model")])
    rules = pd.DataFrame(rows[len(models) :])
    bars = alt.Chart(models).mark_bar().encode(x="skill:Q", y=alt.Y("name:N", sort="-x"))
    lines = alt.Chart(rules).mark_rule(strokeDash=[2, 2]).encode(x="skill:Q", tooltip=["name"])
    skill = (bars + lines).properties(width=560, height=300, title="Skill")
    land = {
        "type": "FeatureCollection",
        "features": [
            {"type": "Feature", "geometry": {"type": "Polygon", "coordinates": [r.tolist()]}}
            for r in land_rings(*BOX)
        ],
    }
    frame = pd.DataFrame(track, columns=["track", "lon", "lat"])
    projection = {"type": "equirectangular"}
    shapes = alt.Chart(alt.Data(values=land["features"])).mark_geoshape(fill="#ece6d6")
    paths = (
        alt.Chart(frame)
        .mark_line(strokeWidth=1)
        .encode(longitude="lon:Q", latitude="lat:Q", detail="track:N", order=alt.Order("index:Q"))
    )
    paths = paths.transform_window(index="row_number()")
    track_map = (shapes + paths).project(**projection).properties(width=560, height=420)
    page = alt.vconcat(skill, track_map.properties(title="Tracks"))
    return page.to_html(inline=True)


def render_ms(browser: str, page: Path, selector: str, charts: int, profile: Path) -> float:
    """Milliseconds from navigation until `charts` elements match `selector` (Chromium)."""
    probe = page.with_suffix(".probe.html")
    script = DONE.replace("SELECTOR", json.dumps(selector)).replace("CHARTS", str(charts))
    probe.write_text(page.read_text() + script)  # last: the bundles spell "</body>" in strings
    flags = [browser, "--headless", "--no-sandbox", "--disable-gpu", "--no-first-run"]
    flags += ["--proxy-server=127.0.0.1:9", f"--user-data-dir={profile}"]
    flags += ["--window-size=1400,900", "--timeout=8000", "--dump-dom"]  # real time, not virtual
    dom = subprocess.run([*flags, probe.as_uri()], capture_output=True, text=True, timeout=180)
    found = re.search(r'data-rendered="([\d.]+)"', dom.stdout)
    if not found:
        raise SystemExit(f"{page.name}: the charts did not render in Chromium")
    return float(found.group(1))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--points", type=int, default=15_000)
    parser.add_argument("--tracks", type=int, default=60)
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    browser = shutil.which("chromium") or shutil.which("chromium-browser")
    if browser is None:
        raise SystemExit("chromium is needed to time the rendering")
    rows, track = sample(args.points, args.tracks)
    figures = {}
    with tempfile.TemporaryDirectory(prefix="vessel-pinn-charts-") as tmp:
        for name, build, selector in (
            ("plotly", plotly_page, ".plotly-graph-div .main-svg .trace"),
            ("altair", altair_page, ".vega-embed svg .mark-line path, .vega-embed canvas"),
        ):
            started = time.perf_counter()
            html = build(rows, track)
            built = time.perf_counter() - started
            page = Path(tmp) / f"{name}.html"
            page.write_text(html)
            charts = 3 if name == "plotly" else 1  # plotly: bars, land, tracks
            times = [
                render_ms(browser, page, selector, charts, Path(tmp) / f"profile-{name}")
                for _ in range(args.repeats)
            ]
            figures[name] = (len(html.encode()) / 1e6, built, statistics.median(times))
    print(f"two charts, {args.points:,} track points on {args.tracks} tracks, land of NY Harbor")
    print(f"{'library':8} {'file (MB)':>10} {'build (s)':>10} {'render (ms)':>12}")
    for name, (size, built, ms) in figures.items():
        print(f"{name:8} {size:10.2f} {built:10.2f} {ms:12.0f}")
    (p_size, p_built, p_ms), (a_size, a_built, a_ms) = figures["plotly"], figures["altair"]
    print(
        f"altair / plotly: file {a_size / p_size:.2f}×, build {a_built / p_built:.2f}×, "
        f"render {a_ms / p_ms:.2f}×"
    )


if __name__ == "__main__":
    main()
