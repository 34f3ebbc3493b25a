"""Run an iterator ahead in a thread, so its work overlaps the work of whoever consumes it."""

import queue
import threading
from collections.abc import Iterator
from typing import TypeVar

T = TypeVar("T")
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
