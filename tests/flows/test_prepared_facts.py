"""Later stages take the data version's facts, not the live config: its grid step names the
minutes in every headline, table and chart, and a grid asking for horizons it lacks stops first."""

import re

import pytest

from flows.ingest import ingest_flow
from flows.prepare import prepare_flow
from flows.report import report_flow
from flows.train_grid import train_flow
from tasks import warehouse
from tasks.config import load_config
from tasks.samples import bundled_sample_path
from tests.configs import edited_config
from tests.conftest import CONFIGS
from tests.flows.smoke import query

pytestmark = pytest.mark.slow  # trains models

SMOKE = CONFIGS / "smoke.toml"

ONE_MINUTE = {
    "interpolate": {"step_s": 60.0},
    "grid": {"architectures": ["lstm"], "targets": ["residual"], "orders": [0]},
}


@pytest.fixture(scope="module")
def one_minute(tmp_path_factory):
    """The bundled NY week prepared on a 1-minute grid, one small model trained and reported."""
    folder = tmp_path_factory.mktemp("one-minute")
    config = edited_config(SMOKE, folder / "one_minute.toml", ONE_MINUTE)
    ingest_flow([str(bundled_sample_path())], config, folder / "data")
    prepare_flow(config, folder / "data")
    train_flow(config, folder / "data")
    report = report_flow(config, folder / "data", folder / "build")
    return folder / "data", config, open(report).read()


def minutes_drawn(html: str, figure: str) -> set[float]:
    """The x values (minutes ahead) of every trace of one Plotly chart of the report."""
    section = html.split(f'<figure id="{figure}">', 1)[1].split("</figure>", 1)[0]
    lists = re.findall(r'"x":\[([^\]]*)\]', section)
    return {float(v) for values in lists for v in values.split(",") if v}


def test_a_one_minute_grid_says_five_steps_are_five_minutes(one_minute):
    data, _, html = one_minute
    # the verdict's sentence: its model, or the best baseline where no model beat it on validation
    assert re.search(r"5 minutes ahead, (the best model|no model beat)", html)
    assert "10 minutes ahead" not in html
    assert minutes_drawn(html, "plot-steps") == {1.0, 2.0, 3.0, 4.0, 5.0}
    cells = re.findall(r"<td>(\d+)</td><td>[\d,]+ ± ", html)  # horizon (min), then ADE ± std
    assert cells and set(cells) == {"5"}
    with warehouse.connect(data, read_only=True) as con:
        rows = warehouse.run_query(
            con, "report_console_headline", {"minutes_per_step": 1.0}
        ).to_pylist()
    assert {r["minutes"] for r in rows} == {5}


def test_a_grid_asking_for_horizons_the_data_lacks_stops_before_training(one_minute, tmp_path):
    data, _, _ = one_minute
    wider = edited_config(
        SMOKE,
        tmp_path / "wider.toml",
        ONE_MINUTE
        | {"windows": {"horizons": [5, 10]}, "grid": ONE_MINUTE["grid"] | {"horizons": [5, 10]}},
    )
    runs_before = query(data, "select count(*) from runs")
    with pytest.raises(warehouse.StageError) as refused:
        train_flow(wider, data)
    message = str(refused.value)
    assert "grid.horizons [5, 10] asks for [10] steps" in message
    assert "(its prepared.json: horizons [5])" in message
    assert query(data, "select count(*) from runs") == runs_before
    assert load_config(SMOKE).grid.horizons == [5]
