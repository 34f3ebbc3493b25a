"""The monthly deployment of the pipeline flow, as declared in `prefect.yaml`, served locally."""

from pathlib import Path

import yaml
from prefect.schedules import Cron

from flows.pipeline import pipeline_flow

PREFECT_YAML = Path(__file__).resolve().parents[1] / "prefect.yaml"


def monthly_deployment() -> dict:
    """The `monthly` entry of prefect.yaml."""
    declared = yaml.safe_load(PREFECT_YAML.read_text())["deployments"]
    return next(d for d in declared if d["name"] == "monthly")


def serve_monthly(
    config_path: str | None, data_dir: str, build_dir: str, cron: str | None = None
) -> None:
    """Serve the pipeline on the declared cron (UTC), with this config and data dir; blocks."""
    declared = monthly_deployment()
    schedule = declared["schedules"][0]
    parameters = declared["parameters"] | {
        "config_path": str(Path(config_path or declared["parameters"]["config_path"]).resolve()),
        "data_dir": str(Path(data_dir).resolve()),
        "build_dir": str(Path(build_dir).resolve()),
    }
    pipeline_flow.serve(
        name=declared["name"],
        schedules=[Cron(cron or schedule["cron"], timezone=schedule["timezone"])],
        parameters=parameters,
        description=declared["description"],
    )
