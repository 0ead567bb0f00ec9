"""Room for every contact: a design pushed off the ends of its rules.

An optimum of Q1 sits on its rules (a contact at the end of where its pin
fits, two pins at the smallest gap), so it leaves no tolerance on that side,
and the plate holes coupled to that contact through the clamp get a zero
position zone. :func:`make_room` moves only the contacts that sit too close,
each by about as much as its own room, and refines the grasp within that
room: the room a contact needs is mostly a fraction of a millimetre, so this
costs far less Q1 than one room for every contact (measured in
docs/solver.md). The room itself comes from the hole zones
(:func:`fixturegen.buildable.room_needed`).

Core module: geometry and linear programming only.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from .candidates import CandidateFilter, Candidates
from .mechanics import simplex_quality
from .numerics import FC_EPS, REFINE_FINISH_STALL_REL
from .refine import (  # the refinement's own steps, here with a room per contact
    _FINISH_ROUNDS,
    _ROOM_EDGE,
    _admitted,
    _contacts,
    _epigraph_lp,
    _feasible_intervals,
    _linearised,
    _pair_dist,
    epigraph_refine,
)

if TYPE_CHECKING:
    from .problem import Problem

__all__ = ["make_room"]


def make_room(problem: Problem, chosen: Candidates, need: np.ndarray,
              rounds: int = _FINISH_ROUNDS) -> tuple[Candidates, float] | None:
    """The grasp ``chosen`` moved so that contact i has ``need[i]`` mm of room
    from the rule ends of its stretch and pins i and j spare
    ``need[i] + need[j]`` beyond the pin spacing, then refined within that room.

    An optimum of Q1 sits on its rules (a contact at the end of where its pin
    fits, two pins at the smallest gap), so it leaves no tolerance on that
    side. The room a contact needs follows from how far its hole zone moves
    it (:func:`fixturegen.zones.sensitivity`), and is mostly a fraction of a
    millimetre. So a push moves only the contacts that sit too close, about
    as far as they need: the refinement's LP step (best linearised Q1) with
    the room as bounds, the spread pins as rows and every contact kept within
    a spacing of the nearest place with room (further for a pin that must
    move apart from another), repeated while the linearised spread falls
    short. A contact whose stretch is shorter than twice its need goes to
    the middle of it. None when the pins cannot be spread or the moved grasp
    is not force closure.
    """
    filt = problem.filt
    need = np.asarray(need, float)
    pin_dist = _pair_dist(problem, need)
    current = chosen
    for _ in range(_PUSHES):
        room = _room_bounds(filt, current, need)
        if _admitted(problem, current, pin_dist - 1e-9) and np.all(
                (room[:, 0] <= 1e-9) & (room[:, 1] >= -1e-9)):
            break  # every contact has its room where it is
        pushed = _push(problem, current, room, pin_dist)
        if pushed is None:
            return None
        current = pushed
    else:
        if not _admitted(problem, current, pin_dist - 1e-9):
            return None
    if simplex_quality(problem.wrench_of(current)) <= FC_EPS:
        return None
    current, q, _ = epigraph_refine(problem, current, rounds=rounds,
                                    stall=REFINE_FINISH_STALL_REL, room=need)
    return current, q


_PUSHES = 4  # LP steps of a push at most (the pin spread is linearised)


def _room_bounds(filt: CandidateFilter, current: Candidates, need: np.ndarray) -> np.ndarray:
    """Offsets (spacings, along the loops) of each contact's stretch with
    room; the middle of it where the stretch is too short."""
    bounds = _feasible_intervals(filt, current, need / filt.spacing, _ROOM_EDGE, clamp=False)
    short = bounds[:, 0] > bounds[:, 1]
    bounds[short] = bounds[short].mean(axis=1, keepdims=True)
    return bounds


def _push(problem: Problem, current: Candidates, room: np.ndarray, pin_dist: np.ndarray
          ) -> Candidates | None:
    """One LP step of :func:`make_room`; ``room`` the contacts' stretches with
    room (:func:`_room_bounds`)."""
    filt, sense = problem.filt, problem.sense
    k = len(current)
    near = np.clip(0.0, room[:, 0], room[:, 1])  # the nearest offset with room
    c = current.pin_centers(problem.options.pin_diameter)
    i, j = np.triu_indices(k, 1)
    short = np.maximum(pin_dist[i, j] - np.linalg.norm(c[i] - c[j], axis=1), 0.0) / filt.spacing
    reach = np.ones(k)
    np.maximum.at(reach, i, 1.0 + short)
    np.maximum.at(reach, j, 1.0 + short)
    lo = np.maximum(room[:, 0], near - reach)
    hi = np.minimum(room[:, 1], near + reach)
    bounds = np.sort(sense * np.column_stack([lo, hi]), axis=1)
    q = simplex_quality(problem.wrench_of(current))
    if q <= FC_EPS:
        return None
    evaluate, gradient = _linearised(problem, current, float(f"{q:.10g}"), pin_dist, apart=True)
    first = evaluate(np.zeros(k))
    if first is None:
        return None
    J, A, b = gradient(first[1])
    x = _epigraph_lp(k)(J, first[0], bounds[:, 0], bounds[:, 1], A, b)
    if x is None:
        return None  # the pins cannot be spread within the contacts' stretches
    trial = _contacts(filt, current, sense * np.round(x[:k], 12))
    # the rooms are the stretches' bounds; the filter's own room (of a search
    # with room) is not this push's
    return trial if filt.without_room().mask(trial).all() else None
