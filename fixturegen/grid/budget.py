"""When the grid search must stop: the part's deadline, checked between pieces of work.

A part has one time limit for everything (solve, grid search, reports), so
the search gets a deadline that leaves the reports their room
(:func:`fixturegen.limits.finish_room`) and stops there with the best design
found so far, marked incomplete, instead of the part timing out.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

__all__ = ["Deadline", "clock", "grid_deadline"]

#: The clock deadlines are read on (a module attribute: a test can count the
#: checks with its own clock instead of racing the wall clock).
clock = time.perf_counter


@dataclass(frozen=True)
class Deadline:
    """``at``: the :data:`clock` value the search must stop at (None: never)."""

    at: float | None = None

    def passed(self) -> bool:
        return self.at is not None and clock() >= self.at


def grid_deadline(start: float, time_limit: float | None) -> float | None:
    """The deadline of a search in a part that began at ``start`` (:data:`clock`)
    with ``time_limit`` seconds: the limit less the room the reports need."""
    from ..limits import finish_room

    if time_limit is None:
        return None
    return start + time_limit - finish_room(time_limit)
