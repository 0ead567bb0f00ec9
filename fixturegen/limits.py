"""Documented limits on what one drawing or one config may cost (docs/limits.md).

Every limit turns a hostile or careless input into one clear error instead of
gigabytes or hours. The values are module attributes, read when used, so an
embedding program (or a test) can change them.
"""

from __future__ import annotations

__all__ = ["MAX_DRAWING_BYTES", "MAX_ENTITIES", "MAX_CURVE_SAMPLES", "PART_SECONDS", "MAX_TIMEOUT",
           "MIN_MEMORY_MB", "MAX_ALIAS_VALUES", "MAX_TEMPLATE_PAGES", "MAX_CANDIDATES",
           "MAX_COORDINATE", "MAX_CONFIG_BYTES", "MAX_YAML_DEPTH", "SCHEDULER_SECONDS"]

#: Size of one drawing file (a 50 MB DXF imports in well under 2 GB).
MAX_DRAWING_BYTES = 100_000_000
#: Entities of a drawing after every INSERT and MINSERT is expanded.
MAX_ENTITIES = 200_000
#: Samples of one ELLIPSE or SPLINE (its flattening error and tangent turn need
#: far fewer on any real curve).
MAX_CURVE_SAMPLES = 100_000
#: Largest coordinate of a drawing, mm, after units and block transforms (float
#: spacing there is 1e-4 mm; beyond it a part's own digits are lost, and squares
#: of 1e300 overflow). Entities past it are skipped with a warning.
MAX_COORDINATE = 1e12
#: Seconds ``solve`` and ``check`` spend on one drawing by default (``--timeout``).
PART_SECONDS = 300.0
#: Largest finite ``timeout`` of a run config, seconds (``.inf`` or null: no limit).
MAX_TIMEOUT = 1_000_000.0
#: Smallest ``executor.memory_mb`` (a worker's code alone takes about 300 MB).
MIN_MEMORY_MB = 512
#: YAML values that aliases of a config may add (an alias bomb adds billions).
MAX_ALIAS_VALUES = 10_000
#: Size of a config file (about 400,000 input lines; YAML reads ~1 MB/s).
MAX_CONFIG_BYTES = 10_000_000
#: Nesting of a config's values (a real config nests 6 deep; ~300 levels
#: exhaust the stack of every walk of the tree).
MAX_YAML_DEPTH = 50
#: A4 pages of one 1:1 plate template (60 pages tile a plate of about 1.5 x 1.4 m;
#: a larger plate gets a one-page note instead of a stack of paper).
MAX_TEMPLATE_PAGES = 60
#: Candidate contacts of one part (the default is about 2,000; the solve's
#: memory and time grow with the count, and one compiled call on millions of
#: them cannot be interrupted by a timeout).
MAX_CANDIDATES = 200_000


#: Seconds to wait for a dask scheduler to answer, and for it to have a worker.
SCHEDULER_SECONDS = 10.0
#: Share of a part's time limit that a search budget leaves for what follows the
#: search (tolerance intervals, load check, plate, reports), at least
#: :data:`FINISH_SECONDS`.
FINISH_SHARE = 0.2
FINISH_SECONDS = 1.0


# (not a limit itself, so not in __all__, which lists the limits)
def finish_room(time_limit: float) -> float:
    """Seconds a budgeted search must leave of ``time_limit`` for the finish."""
    return max(FINISH_SECONDS, FINISH_SHARE * time_limit)


def budget_fits(budget_s: float | None, time_limit: float | None) -> bool:
    """Can a search budget end, and the part be finished and reported, before
    the part's time limit? (Else the part would time out with no result:
    refused before it runs.)"""
    return (budget_s is None or time_limit is None
            or budget_s + finish_room(time_limit) <= time_limit)
