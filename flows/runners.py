"""The task runner of the fanned-out stages: local worker processes, or a Dask cluster."""

from collections.abc import Callable
from typing import Any

from prefect.task_runners import ProcessPoolTaskRunner, ThreadPoolTaskRunner

from tasks.config import ExecutorConfig


def task_runner(executor: ExecutorConfig, initializer: Callable[..., None] | None = None) -> Any:
    """Local worker processes (each set up by `initializer(1)`), or a Dask cluster."""
    if executor.kind == "dask":
        from prefect_dask import DaskTaskRunner

        if executor.address:
            return DaskTaskRunner(address=executor.address)
        return DaskTaskRunner(
            cluster_kwargs={"n_workers": executor.workers, "threads_per_worker": 1}
        )
    if initializer is None:
        return ProcessPoolTaskRunner(max_workers=executor.workers)
    return ProcessPoolTaskRunner(
        max_workers=executor.workers, initializer=initializer, initargs=(1,)
    )


def bucket_runner(executor: ExecutorConfig, points: int) -> tuple[Any, str]:
    """The task runner of the trip-points buckets, and where it runs them, in words: threads of
    this process when a process executor has fewer than `pool_min_points` points to build."""
    if executor.kind == "process" and points < executor.pool_min_points:
        return ThreadPoolTaskRunner(max_workers=executor.workers), "threads of this process"
    where = "the Dask cluster" if executor.kind == "dask" else f"{executor.workers} processes"
    return task_runner(executor), where
