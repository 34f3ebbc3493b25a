"""The smoke report as a reader sees it: in headless Chromium without network, and `status`."""

import html as html_lib
import json
import os
import re
import shutil
import subprocess
from pathlib import Path

import pytest

from tasks import warehouse
from tasks.config import load_config
from tasks.train.grid import expand_grid
from tests.flows.smoke import PLOTS, PROBE, SMOKE, TABLES

pytestmark = pytest.mark.slow  # trains models


def chromium() -> str | None:
    return shutil.which("chromium") or shutil.which("chromium-browser")


def _headless(report: Path) -> list[str]:
    """Chromium's command line with every network path but loopback closed."""
    browser = chromium()
    if browser is None:
        if os.environ.get("CI") == "true":
            pytest.fail("chromium is missing in CI (.ci/run installs it)")
        pytest.skip("chromium is not installed")
    return [
        browser,
        "--headless",
        "--no-sandbox",
        "--disable-gpu",
        "--disable-background-networking",
        "--disable-component-update",
        "--disable-sync",
        "--no-first-run",
        "--disable-quic",
        "--proxy-server=127.0.0.1:9",
        "--proxy-bypass-list=<-loopback>",
        "--enable-logging=stderr",
        f"--user-data-dir={report.parent / '.chromium'}",
        "--window-size=1400,900",
    ]


def test_report_in_headless_chromium_without_network(report):
    flags = _headless(report)
    html = report.read_text()
    assert "<script src" not in html and "cdn" not in html.split("<body>")[1][:2000].lower()
    probe = report.parent / "probe.html"  # the report plus a script that measures its layout
    probe.write_text(html.replace("</body>", PROBE + "</body>"))
    dom = subprocess.run(
        [*flags, "--virtual-time-budget=20000", "--dump-dom", probe.as_uri()],
        capture_output=True,
        text=True,
        timeout=180,
    )
    assert dom.returncode == 0
    for table in TABLES:
        assert f'id="table-{table}"' in dom.stdout
    for plot in PLOTS:
        assert f'id="plot-{plot}"' in dom.stdout
    assert "CONSOLE" not in dom.stderr  # no console messages, errors included
    found = re.search(r'data-probe="([^"]*)"', dom.stdout)
    assert found, "the layout probe did not run"
    layout = json.loads(html_lib.unescape(found.group(1)))
    assert layout["width"] == 1400  # the layout of a 1400-px-wide window
    assert layout["headline"] <= 900 and layout["skill"] <= 900  # within the page's first 900 px
    assert layout["charts"] >= 12 and layout["drawn"] == layout["charts"]  # none left empty
    assert layout["skill_bars"] >= 2 and layout["forest"] >= 3  # models' skill, physics intervals
    assert layout["map_land"] == 1 and layout["map_splits"] >= 2  # tracks on a coastline
    assert layout["prior_land"] == 1 and layout["prior_cells"] >= 10
    assert layout["strata"] >= 2 and layout["calibration"] >= 4
    assert layout["ellipses"] >= 2 and layout["track_land"] >= 1  # regions, land under windows
    assert layout["svg_text"] >= 5  # axes drew their ticks
    shot = report.parent / "screenshot.png"
    subprocess.run(
        [*flags, "--virtual-time-budget=20000", f"--screenshot={shot}", report.as_uri()],
        capture_output=True,
        timeout=180,
    )
    assert shot.exists() and shot.stat().st_size > 10_000
    shutil.rmtree(report.parent / ".chromium", ignore_errors=True)


def test_status_counts_finished_runs_and_finds_the_report(trained, report):
    from tasks.inspect.status import describe_status

    data, outcome = trained
    con = warehouse.connect(data, read_only=True)
    try:
        text = describe_status(con, data, load_config(SMOKE), report.parent.parent, expand_grid)
    finally:
        con.close()
    assert "2020-12: 1 file(s)" in text
    assert [line for line in text.splitlines() if "2020-12" in line][0].endswith("prepared")
    assert f"data version: {outcome['data_version']}" in text
    assert "20 runs — 20 finished, 0 failed, 0 missing" in text
    assert str(report.resolve()) in text
