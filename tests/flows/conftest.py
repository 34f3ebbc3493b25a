"""Flows run for real against Prefect's test harness (a temporary local API), once per session."""

from pathlib import Path

import pytest


@pytest.fixture(scope="session", autouse=True)
def prefect_api():
    from prefect.testing.utilities import prefect_test_harness

    with prefect_test_harness(server_startup_timeout=60):
        yield


@pytest.fixture(scope="session")
def trained(tmp_path_factory):
    """A data dir with the bundled sample ingested, prepared and the smoke grid trained."""
    from flows.ingest import ingest_flow
    from flows.prepare import prepare_flow
    from flows.train_grid import train_flow
    from tasks.config import load_config
    from tasks.samples import bundled_sample_path
    from tests.flows.smoke import SMOKE

    data = tmp_path_factory.mktemp("smoke")
    ingest_flow([str(bundled_sample_path())], load_config(SMOKE), data)
    prepare_flow(load_config(SMOKE), data)
    outcome = train_flow(load_config(SMOKE), data)
    return data, outcome


@pytest.fixture(scope="session")
def report(trained, tmp_path_factory):
    """The smoke grid's report, rendered once."""
    from flows.report import report_flow
    from tasks.config import load_config
    from tests.flows.smoke import SMOKE

    data, _ = trained
    build = tmp_path_factory.mktemp("build")
    return Path(report_flow(load_config(SMOKE), data, build))
