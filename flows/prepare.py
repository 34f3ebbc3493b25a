"""The prepare flow: SQL stages to trips, then trip points, split and windows, gated throughout."""

from pathlib import Path
from typing import Any, Literal

from prefect import flow

from tasks.config import Config
from tasks.prepare.gates import gate_params, gate_task
from tasks.prepare.prepared import describe_task
from tasks.prepare.quality import StageCounts
from tasks.prepare.split import split_task
from tasks.prepare.sql_stages import build_clean_task, build_trips_task
from tasks.prepare.trip_points import trip_points_task
from tasks.prepare.versions import plan_version_task, publish_task, shaping_settings, staging_task
from tasks.prepare.windows import windows_task

Until = Literal["clean", "trips", "windows"]


@flow(name="prepare", log_prints=False)
def prepare_flow(config: Config, data_dir: Path, until: Until = "windows") -> dict[str, Any]:
    """Build every stage in order; a failed gate stops the flow before the next stage."""
    settings = shaping_settings(config)
    version, published = plan_version_task(data_dir, settings, config.warehouse)
    if published and until == "windows":
        return {"data_version": version, "status": "up to date", "stages": []}
    params, resources = (
        gate_params(config),
        {"quality": config.quality, "settings": config.warehouse},
    )
    gate_task(data_dir, "stg_positions", params, **resources)
    stages = [build_clean_task(data_dir, config.clean, dict(config.sources), config.warehouse)]
    gate_task(data_dir, "int_positions_clean", params, **resources)
    if until != "clean":
        stages += build_trips_task(data_dir, config.clean, config.warehouse)
        gate_task(data_dir, "int_trips", params, **resources)
    if until != "windows":
        return {"data_version": version, "status": f"built until {until}", "stages": stages}
    staging = staging_task(data_dir, version)
    staged = params | {"staging": staging}
    dropped = trip_points_task(
        data_dir, staging, config.interpolate, config.segments, config.warehouse
    )
    gate_task(data_dir, "fct_trip_points", staged, **resources)
    vessels = split_task(staging, config.split)
    windows = windows_task(staging, config.windows, config.interpolate.step_s)
    gate_task(data_dir, "fct_windows", staged, **resources)
    trips_in = dropped.pop("trips_in")
    segments = StageCounts("fct_segments", trips_in, trips_in - sum(dropped.values()), dropped)
    counts = {"vessels": vessels, "windows": windows}
    describe_task(staging, version, settings)
    publish_task(data_dir, staging, version, segments, counts, config.warehouse)
    return {"data_version": version, "status": "prepared", "stages": [*stages, segments], **counts}
