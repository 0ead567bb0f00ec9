"""The importer keeps ezdxf quiet about the repairs it reports itself, only in
its own thread and only while it reads: the ``ezdxf`` logger is left as found."""

from __future__ import annotations

import logging
import threading

import pytest

from fixturegen.importers._read import quiet_ezdxf

LOG = logging.getLogger("ezdxf")


class Collect(logging.Handler):
    def __init__(self) -> None:
        super().__init__(logging.DEBUG)
        self.messages: list[str] = []

    def emit(self, record: logging.LogRecord) -> None:
        self.messages.append(record.getMessage())


@pytest.fixture
def collected():
    handler = Collect()
    level = LOG.level
    LOG.addHandler(handler)
    LOG.setLevel(logging.DEBUG)
    yield handler.messages
    LOG.removeHandler(handler)
    LOG.setLevel(level)


def test_quiet_inside_loud_after_and_the_logger_left_as_found(collected):
    level, filters = LOG.level, list(LOG.filters)
    with quiet_ezdxf():
        LOG.warning("repaired handle")
        with quiet_ezdxf():  # nested blocks
            LOG.warning("nested")
        LOG.warning("still inside")
        LOG.critical("critical gets through")
        assert LOG.level == level  # the level is never changed
    LOG.warning("after")
    assert collected == ["critical gets through", "after"]
    assert LOG.level == level and LOG.filters == filters


def test_other_threads_keep_their_messages(collected):
    inside, logged = threading.Event(), threading.Event()

    def other() -> None:
        inside.wait(10)
        LOG.warning("from another thread")
        logged.set()

    t = threading.Thread(target=other)
    t.start()
    with quiet_ezdxf():
        inside.set()
        logged.wait(10)
        LOG.warning("from the importing thread")
    t.join()
    assert collected == ["from another thread"]


def test_overlapping_blocks_in_threads_restore_the_logger(collected):
    """The old level swap lost the original level when two threads overlapped."""
    level, filters = LOG.level, list(LOG.filters)
    first_in, second_in, first_out = threading.Event(), threading.Event(), threading.Event()

    def first() -> None:
        with quiet_ezdxf():
            first_in.set()
            second_in.wait(10)
        first_out.set()

    def second() -> None:
        first_in.wait(10)
        with quiet_ezdxf():
            second_in.set()
            first_out.wait(10)
            LOG.warning("second thread, inside")

    threads = [threading.Thread(target=first), threading.Thread(target=second)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    LOG.warning("after both")
    assert collected == ["after both"]
    assert LOG.level == level and LOG.filters == filters
