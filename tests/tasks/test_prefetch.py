"""The read-ahead thread: same items in order, errors raised in the consumer, early stops clean."""

import threading

import pytest

from tasks.ingest.prefetch import ahead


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
