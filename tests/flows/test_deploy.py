"""The monthly deployment as declared: entrypoint, parameters and cron dates (no server needed)."""

import inspect
from datetime import UTC, datetime

from cronsim import CronSim

from flows.deploy import monthly_deployment, monthly_flow


def test_monthly_deployment_runs_the_entry_flow_that_reads_the_config_once():
    declared = monthly_deployment()
    module, name = declared["entrypoint"].split(":")
    assert module == "flows/deploy.py" and name == monthly_flow.fn.__name__
    assert set(declared["parameters"]) == {"files", "config_path", "data_dir", "build_dir"}
    assert set(declared["parameters"]) == set(inspect.signature(monthly_flow.fn).parameters)


def test_cron_fires_at_three_utc_on_the_second_of_each_month():
    schedule = monthly_deployment()["schedules"][0]
    assert schedule["timezone"] == "UTC"
    dates = CronSim(schedule["cron"], datetime(2026, 12, 12, tzinfo=UTC))
    upcoming = [next(dates) for _ in range(3)]
    assert upcoming == [datetime(2027, m, 2, 3, 0, tzinfo=UTC) for m in (1, 2, 3)]
