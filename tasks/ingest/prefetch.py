"""Run an iterator ahead in a thread, or a function over it in a few, so their work overlaps
the work of whoever consumes it."""

import queue
import threading
from collections import deque
from collections.abc import Callable, Generator, Iterator
from concurrent.futures import Future, ThreadPoolExecutor
from typing import TypeVar

T = TypeVar("T")
R = TypeVar("R")
_END = object()
POLL_S = 0.1


def _put(slots: queue.Queue, entry: tuple, stop: threading.Event) -> bool:
    """Put `entry` once there is room; False when the consumer has stopped first."""
    while not stop.is_set():
        try:
            slots.put(entry, timeout=POLL_S)
            return True
        except queue.Full:
            continue
    return False


def _produce(items: Iterator, slots: queue.Queue, stop: threading.Event) -> None:
    try:
        for item in items:
            if not _put(slots, (item, None), stop):
                return
        _put(slots, (_END, None), stop)
    except BaseException as exc:  # handed to the consumer, raised there
        _put(slots, (_END, exc), stop)
    finally:
        close = getattr(items, "close", None)
        if close is not None:
            close()


def ahead(items: Iterator[T], depth: int = 2) -> Iterator[T]:
    """The same items in the same order, made by a background thread up to `depth` ahead.

    An exception of the iterator is raised in the consumer; a consumer that stops early stops
    the thread (after the item it is making) and closes the iterator there.
    """
    slots: queue.Queue = queue.Queue(depth)
    stop = threading.Event()
    thread = threading.Thread(target=_produce, args=(items, slots, stop), daemon=True)
    thread.start()
    try:
        while True:
            item, error = slots.get()
            if error is not None:
                raise error
            if item is _END:
                return
            yield item
    finally:
        stop.set()
        thread.join()


def ordered_map(
    function: Callable[[T], R], items: Iterator[T], workers: int = 2, depth: int = 4
) -> Generator[R, None, None]:
    """`function` of each item, in the items' order, computed by `workers` threads up to
    `depth` items ahead (worth it where `function` releases the GIL: numpy, polars, pyarrow).

    An exception of `function` or of the iterator is raised in the consumer after the results
    before it; a consumer that stops early cancels what has not started and waits for the rest.
    """
    pending: deque[Future] = deque()
    pool = ThreadPoolExecutor(workers, thread_name_prefix="ordered-map")
    failed: list[BaseException] = []
    source = _until_error(items, failed)
    try:
        for item in source:
            pending.append(pool.submit(function, item))
            if len(pending) >= depth:
                yield pending.popleft().result()
        while pending:
            yield pending.popleft().result()
        if failed:
            raise failed[0]
    finally:
        source.close()  # closes `items` too (a read-ahead thread stops)
        pool.shutdown(wait=True, cancel_futures=True)


def _until_error(items: Iterator[T], failed: list[BaseException]) -> Iterator[T]:
    """The items up to the first exception of the iterator, which goes into `failed`."""
    try:
        yield from items
    except Exception as exc:
        failed.append(exc)
