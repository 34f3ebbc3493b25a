"""The read-ahead thread and the ordered thread map: same items in order, errors raised in the
consumer after what came before them, early stops clean."""

import itertools
import threading
import time

import pytest

from tasks.ingest.prefetch import ahead, ordered_map


def test_items_arrive_in_order_and_are_made_off_the_consumers_thread():
    makers = set()

    def numbers():
        for i in range(100):
            makers.add(threading.get_ident())
            yield i

    assert list(ahead(numbers())) == list(range(100))
    assert makers and threading.get_ident() not in makers


def test_an_error_of_the_iterator_is_raised_in_the_consumer_after_the_items_before_it():
    def failing():
        yield 1
        raise ValueError("line 7 is malformed")

    got = []
    with pytest.raises(ValueError, match="line 7"):
        for item in ahead(failing()):
            got.append(item)
    assert got == [1]


def test_a_consumer_that_stops_early_closes_the_iterator_and_ends_the_thread():
    closed = threading.Event()

    def endless():
        try:
            i = 0
            while True:
                yield i
                i += 1
        finally:
            closed.set()

    before = threading.active_count()
    items = ahead(endless(), depth=2)
    assert next(items) == 0
    items.close()
    assert closed.is_set()
    assert threading.active_count() == before


def test_the_map_keeps_the_order_when_later_items_finish_first_and_uses_several_threads():
    workers = set()

    def slow_for_small(i: int) -> int:
        workers.add(threading.get_ident())
        time.sleep(0.002 * (i % 3 == 0))  # every third item finishes after the next ones
        return i * i

    assert list(ordered_map(slow_for_small, iter(range(60)), workers=3, depth=6)) == [
        i * i for i in range(60)
    ]
    assert len(workers) > 1 and threading.get_ident() not in workers


def test_an_error_of_the_map_comes_after_the_results_before_it():
    def failing(i: int) -> int:
        if i == 5:
            raise ValueError("chunk 5: malformed CSV after line 250,001")
        return i

    got = []
    with pytest.raises(ValueError, match="chunk 5"):
        for item in ordered_map(failing, iter(range(20)), workers=2, depth=4):
            got.append(item)
    assert got == [0, 1, 2, 3, 4]


def test_an_error_of_the_items_comes_after_the_results_before_it():
    def items():
        yield from range(3)
        raise OSError("zip is truncated")

    got = []
    with pytest.raises(OSError, match="truncated"):
        for item in ordered_map(lambda i: -i, items(), workers=2, depth=8):
            got.append(item)
    assert got == [0, -1, -2]


def test_a_consumer_that_stops_the_map_early_leaves_no_thread_and_no_work_queued():
    started = []

    def work(i: int) -> int:
        started.append(i)
        return i

    before = threading.active_count()
    mapped = ordered_map(work, iter(range(1_000)), workers=2, depth=4)
    assert next(mapped) == 0
    mapped.close()
    assert threading.active_count() == before
    assert len(started) <= 5  # what was submitted before the stop, not the other 995


def test_stopping_the_map_closes_a_read_ahead_it_reads_from():
    closed = threading.Event()

    def endless():
        try:
            yield from itertools.count()
        finally:
            closed.set()

    before = threading.active_count()
    mapped = ordered_map(lambda i: i + 1, ahead(endless()), workers=2, depth=4)
    assert next(mapped) == 1
    mapped.close()
    assert closed.is_set()
    assert threading.active_count() == before
