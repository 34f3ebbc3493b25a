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
from tests.flows.smoke import PLOTS, PROBE, SMOKE, TABLES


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
    probe = report.parent / "probe.html"  # the report plus a script that measures its layout
    probe.write_text(report.read_text().replace("</body>", PROBE + "</body>"))
    dom = subprocess.run(
        [*flags, "--dump-dom", probe.as_uri()], capture_output=True, text=True, timeout=120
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
    assert layout["verdict"] <= layout["height"] <= 900  # the verdict is on the first screen
    assert layout["verdict"] < layout["table"]  # and above the first table
    assert layout["forest"] >= 3 and layout["map"] >= 10  # intervals drawn, tracks drawn
    assert layout["prior"] >= 10 and layout["strata"] >= 4  # the prior's cells, strata bars
    assert layout["calibration"] >= 4  # observed 50 / 90 % of a model and a baseline, nominal
    assert layout["ellipses"] >= 2  # a 90 % region on the track plots
    shot = report.parent / "screenshot.png"
    subprocess.run(
        [*flags, f"--screenshot={shot}", report.as_uri()], capture_output=True, timeout=120
    )
    assert shot.exists() and shot.stat().st_size > 10_000
    shutil.rmtree(report.parent / ".chromium", ignore_errors=True)


def test_status_counts_finished_runs_and_finds_the_report(trained, report):
    from tasks.inspect.status import describe_status

    data, outcome = trained
    con = warehouse.connect(data, read_only=True)
    try:
        text = describe_status(con, data, load_config(SMOKE), report.parent.parent)
    finally:
        con.close()
    assert "2020-12: 1 file(s)" in text
    assert [line for line in text.splitlines() if "2020-12" in line][0].endswith("prepared")
    assert f"data version: {outcome['data_version']}" in text
    assert "20 runs — 20 finished, 0 failed, 0 missing" in text
    assert str(report.resolve()) in text
