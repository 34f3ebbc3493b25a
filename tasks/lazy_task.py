"""Prefect's `@task`, built on first use: a command that runs no flow never imports Prefect."""

import functools
from collections.abc import Callable
from typing import Any


class LazyTask:
    """A Prefect task over `fn`, created the first time it is called, submitted or mapped."""

    def __init__(self, fn: Callable[..., Any], options: dict[str, Any]) -> None:
        functools.update_wrapper(self, fn)
        self.fn, self._options, self._task = fn, options, None

    @property
    def prefect_task(self) -> Any:
        """The Prefect `Task` (Prefect is imported here, once)."""
        if self._task is None:
            from prefect import task as prefect_task

            self._task = prefect_task(**self._options)(self.fn)
        return self._task

    def __call__(self, *args: Any, **kwargs: Any) -> Any:
        return self.prefect_task(*args, **kwargs)

    def __getattr__(self, name: str) -> Any:  # submit, map, with_options, …
        if name.startswith("_"):  # unpickling looks for dunders before __dict__ is back
            raise AttributeError(name)
        return getattr(self.prefect_task, name)


def task(**options: Any) -> Callable[[Callable[..., Any]], LazyTask]:
    """`prefect.task(**options)`, deferred until the task is first used."""
    return lambda fn: LazyTask(fn, options)
