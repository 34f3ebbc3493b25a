"""The prepare flow: SQL stages to trips, then trip points, split and windows, gated throughout."""

from pathlib import Path
from typing import Any, Literal

from prefect import flow, unmapped

from flows.runners import task_runner
from tasks.config import Config
from tasks.prepare.buckets import bucket_task, combine_task, export_buckets_task, segment_counts
from tasks.prepare.gates import gate_params, gate_task
from tasks.prepare.prepared import describe_task
from tasks.prepare.split_stage import split_task
from tasks.prepare.sql_stages import build_clean_task, build_trips_task
from tasks.prepare.trip_cache import cache_dir
from tasks.prepare.versions import plan_version_task, publish_task, shaping_settings, staging_task
from tasks.prepare.windows import windows_task

Until = Literal["clean", "trips", "windows"]


@flow(name="trip-points", log_prints=False)
def trip_points_flow(config: Config, data_dir: Path, staging: str) -> dict[str, int]:
    """Interpolate the new or changed trips bucket by bucket on the flow's task runner, then
    merge them with the cached ones."""
    cache = str(cache_dir(data_dir, config.interpolate, config.segments))
    count = config.executor.prepare_buckets
    buckets = export_buckets_task(data_dir, staging, count, cache, config.warehouse)
    futures = bucket_task.map(
        unmapped(staging), buckets, unmapped(config.interpolate), unmapped(config.segments)
    )
    built = [future.result() for future in futures]
    return combine_task(data_dir, staging, cache, built, config.segments, config.warehouse)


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
    runner = task_runner(config.executor)
    dropped = trip_points_flow.with_options(task_runner=runner)(config, data_dir, staging)
    gate_task(data_dir, "fct_trip_points", staged, **resources)
    vessels, cut = split_task(staging, config.split, config.segments.min_duration_h)
    windows = windows_task(staging, config.windows, config.interpolate.step_s)
    gate_task(data_dir, "fct_windows", staged, **resources)
    segments, trips = segment_counts(dropped, cut)
    counts = {"vessels": vessels, "windows": windows}
    describe_task(staging, version, settings)
    publish_task(data_dir, staging, version, segments, counts, config.warehouse)
    stages.append(segments)
    return {
        "data_version": version,
        "status": "prepared",
        "stages": stages,
        "trips": trips,
        **counts,
    }
