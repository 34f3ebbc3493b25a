"""The prepare flow: SQL stages from the archive to trips, a data-quality gate after each."""

from typing import Literal

from prefect import flow

from tasks.config import load_config
from tasks.quality import gate_task
from tasks.sql_stages import StageCounts, build_clean_task, build_trips_task

Until = Literal["clean", "trips"]


@flow(name="prepare", log_prints=False)
def prepare_flow(
    config_path: str | None = None, data_dir: str = "data", until: Until = "trips"
) -> list[StageCounts]:
    """Build the stages in order; a failed gate stops the flow before the next stage."""
    config = load_config(config_path)
    settings = config.warehouse
    gate = {"data_dir": data_dir, "clean": config.clean, "quality": config.quality}
    gate_task(gate="stg_positions", settings=settings, **gate)
    counts = [build_clean_task(data_dir, config.clean, dict(config.sources), settings)]
    gate_task(gate="int_positions_clean", settings=settings, **gate)
    if until == "clean":
        return counts
    counts += build_trips_task(data_dir, config.clean, settings)
    gate_task(gate="int_trips", settings=settings, **gate)
    return counts
