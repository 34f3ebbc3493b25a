"""The monthly deployment of the pipeline, as declared in `prefect.yaml`, and its entry flow."""

import yaml
from prefect import flow
from prefect.schedules import Cron

from flows.edge import absolute, read_config
from flows.pipeline import pipeline_flow
from tasks.repo import REPO_ROOT

PREFECT_YAML = REPO_ROOT / "prefect.yaml"


@flow(name="vessel-pinn", log_prints=False)
def monthly_flow(files: list[str], config_path: str | None, data_dir: str, build_dir: str) -> dict:
    """The deployment's entry point: read the config and resolve the folders once, then run."""
    config = read_config(config_path)
    return pipeline_flow(files, config, absolute(data_dir), absolute(build_dir))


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
        "config_path": str(absolute(config_path or declared["parameters"]["config_path"])),
        "data_dir": str(absolute(data_dir)),
        "build_dir": str(absolute(build_dir)),
    }
    monthly_flow.serve(
        name=declared["name"],
        schedules=[Cron(cron or schedule["cron"], timezone=schedule["timezone"])],
        parameters=parameters,
        description=declared["description"],
    )
