"""Numerical thresholds of the core, named in one place (not to be confused
with the locator tolerances of fixture/tolerance.py).

Each one guards a decision taken on floating-point numbers; the comment says
what it protects. Changing any of them changes results.
"""

from __future__ import annotations

# a grasp is force closure only when Q1 > FC_EPS (docs/mechanics.md)
FC_EPS = 1e-9
# the LP certificate calls the origin strictly inside when its margin exceeds this
CERT_TOL = 1e-9
# scores are rounded to this many decimals before they decide anything, so the
# rounding noise of a moved, rotated or mirrored copy cannot flip a choice
SCORE_DECIMALS = 12
# a step improves Q1 only by more than max(GAIN_ABS, GAIN_REL * |Q1|)
GAIN_ABS = 1e-11
GAIN_REL = 1e-9
# a simplex whose |B|max * |A|max exceeds this is numerically singular
INVERSE_CONDITION = 1e9
# a rank-one swap with |y_j| below this is degenerate (the new simplex is flat)
PIVOT_MIN = 1e-12
# |det| at or below this: no inverse in the batched climb
DET_MIN = 1e-300
# floor of the pin-spacing distance, so coincident pins are never allowed
PIN_DIST_MIN = 1e-9
# a later grasp replaces the best so far only when better by this factor
BETTER_REL = 1e-9
# closed-form Q1 and Qhull's must agree to this (relative)
QHULL_AGREE_REL = 1e-7
# canonical coordinates are rounded to this many decimals
CANONICAL_DIGITS = 10
# singular values above RANK_TOL * sqrt(N) (of wrenches scaled to |w|max = 1) count for the rank
RANK_TOL = 1e-9
# a principal axis is oriented by the link index when its first moment exceeds this
CANONICAL_SIGN = 1e-9
# floor of squared norms and divisors that may vanish (an underflow guard, not a threshold)
TINY = 1e-300
# a candidate adds a new direction to an LP support when its squared residual exceeds this
SPAN_MIN = 1e-18
# the epigraph refinement stops when the LP predicts a rise below REFINE_RISE_MIN (in units
# of the starting Q1), when its trust radius falls below REFINE_RADIUS_MIN (spacings), or
# when a round gains less than REFINE_STALL_REL
REFINE_RISE_MIN = 1e-6
REFINE_RADIUS_MIN = 1e-6
REFINE_STALL_REL = 1e-6
# the long finish of the best optima stops at a round gaining less than this: a climb
# that creeps by 1e-4 a round for 16 rounds costs half a second for 0.1 % (measured)
REFINE_FINISH_STALL_REL = 3e-4
# relative margin on the certified radius r against rounding in the final tolerance check
TOLERANCE_SAFE = 1e-9
# mm: two pins anywhere in their intervals may come this much closer than the spacing
PIN_CLEAR_MM = 1e-9
