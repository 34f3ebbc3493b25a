"""The prepare flow: SQL stages to trips, then trip points, split and windows, gated throughout."""

from collections.abc import Callable
from pathlib import Path
from typing import Any, Literal

from prefect import flow, unmapped

from flows.runners import bucket_runner
from tasks import progress
from tasks.cleaning.sql_stages import (
    build_clean_task,
    build_trips_task,
    month_positions_task,
    plan_clean_task,
)
from tasks.config import Config, InterpolateConfig, SegmentsConfig
from tasks.dataset.version import shaping_settings
from tasks.prepare.publish import (
    describe_task,
    plan_version_task,
    publish_task,
    staging_task,
    unchanged_outcome,
)
from tasks.prepare.quality.gates import gate_params, gate_task
from tasks.prepare.split.stage import split_task
from tasks.prepare.traffic_cells import traffic_prior_task
from tasks.prepare.trip_points.buckets import (
    bucket_task,
    combine_task,
    export_buckets_task,
    segment_counts,
)
from tasks.prepare.trip_points.trip_cache import cache_dir
from tasks.prepare.windows import windows_task
from tasks.stage_counts import StageCounts

Until = Literal["clean", "trips", "windows"]


@flow(name="trip-points", log_prints=False)
def trip_points_flow(
    staging: str, buckets: list[str], interpolate: InterpolateConfig, segments: SegmentsConfig
) -> list[int]:
    """Interpolate the new or changed trips bucket by bucket on the flow's task runner."""
    futures = bucket_task.map(unmapped(staging), buckets, unmapped(interpolate), unmapped(segments))
    return [future.result() for future in futures]


def _trip_points(config: Config, data_dir: Path, staging: str) -> tuple[dict[str, int], str]:
    """Export the trips the cache lacks, build them where they are cheapest, merge the rest;
    the trip counts and the cache."""
    cache = str(cache_dir(data_dir, config.interpolate, config.segments))
    count = config.executor.prepare_buckets
    buckets, points = export_buckets_task(data_dir, staging, count, cache, config.warehouse)
    runner, where = bucket_runner(config.executor, points)
    progress.report(f"prepare: {points:,} points to interpolate, on {where}")
    built = trip_points_flow.with_options(task_runner=runner)(
        staging, buckets, config.interpolate, config.segments
    )
    combined = combine_task(data_dir, staging, cache, built, config.segments, config.warehouse)
    return combined, cache


def _sql_stages(
    config: Config, data_dir: Path, until: Until, gate: Callable[[str], Any]
) -> tuple[list[StageCounts], list[str] | None]:
    """The SQL stages up to `until`, each gated; their counts, and the months cleaned."""
    sources = dict(config.sources)
    gate(
        "stg_positions",
        {"months": plan_clean_task(data_dir, config.clean, sources, config.warehouse)},
    )
    clean, cleaned = build_clean_task(data_dir, config.clean, sources, config.warehouse)
    gate("int_positions_clean")
    if until == "clean":
        return [clean], cleaned
    trips = build_trips_task(data_dir, config.clean, config.warehouse)
    gate("int_trips")
    return [clean, *trips], cleaned


@flow(name="prepare", log_prints=False)
def prepare_flow(config: Config, data_dir: Path, until: Until = "windows") -> dict[str, Any]:
    """Build every stage in order; a failed gate stops the flow before the next stage."""
    settings = shaping_settings(config)
    version, months, published = plan_version_task(data_dir, settings, config.warehouse)
    if published and until == "windows":
        return unchanged_outcome(version)
    params = gate_params(config)
    resources = {"quality": config.quality, "settings": config.warehouse}

    def gate(stage: str, extra: dict | None = None) -> None:
        gate_task(data_dir, stage, params | (extra or {}), **resources)

    stages, cleaned = _sql_stages(config, data_dir, until, gate)
    if until != "windows":
        return {"data_version": version, "status": f"built until {until}", "stages": stages}
    staging = staging_task(data_dir, version)
    dropped, trip_cache = _trip_points(config, data_dir, staging)
    gate("fct_trip_points", {"staging": staging, "trip_cache": trip_cache})
    positions = month_positions_task(data_dir, config.warehouse)
    split = split_task(staging, config.split, config.segments.min_duration_h, positions)
    windows = windows_task(data_dir, staging, config.windows, config.interpolate.step_s)
    gate("fct_windows", {"staging": staging})
    longest = max(config.windows.horizons)
    traffic_prior_task(
        data_dir, staging, config.prior, config.interpolate.step_s, longest, config.warehouse
    )
    gate("fct_traffic_cells", {"staging": staging})
    segments, trips = segment_counts(dropped, split.dropped)
    counts = {"vessels": split.vessels, "windows": windows}
    describe_task(staging, version, settings, split.months, split.partial)
    publish_task(data_dir, staging, version, segments, counts, months, config.warehouse)
    work = trips | {"cleaned_months": cleaned}
    return {"data_version": version, "status": "prepared", "stages": [*stages, segments]} | {
        "trips": work,
        **counts,
    }
