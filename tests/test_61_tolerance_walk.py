"""The tolerance walk on contours drawn as one SPLINE: its cost follows the
walk's length and the curve's turn, not how many samples the curve has, and
the intervals stay certified.

A nested layout whose contours are single SPLINEs with sharp corners (knots
of full multiplicity) made the per-piece curvature bound huge, so every gap
of the whole contour was sampled at the finest step and split again by the
Lipschitz check: 30 million evaluated rows, 4.5 GB, for parts that solve in
half a second without tolerances.
"""

from __future__ import annotations

from pathlib import Path

import ezdxf
import numpy as np
import pytest
from test_20_fixture_tolerance import check_intervals

from fixturegen.fixture import tolerance
from fixturegen.importers import ImportSettings, load_part
from fixturegen.model import Curve
from fixturegen.options import SolveOptions
from fixturegen.solver import solve

FAST = SolveOptions(candidates=300, restarts=1, starts=4, kicks=0)
#: Far more than a walk of this part needs (about 5,000 samples); the walk
#: before the fix evaluated millions.
CAP = 60_000


def spline_plate(path: Path, per_edge: int) -> Path:
    """An L-shaped plate drawn as one cubic SPLINE with a sharp corner at each
    vertex (a control point repeated three times) and ``per_edge`` control
    points along each edge, plus a round hole."""
    doc = ezdxf.new("R2010")
    doc.header["$INSUNITS"] = 4
    corners = [(0, 0), (80, 0), (80, 30), (50, 30), (50, 45), (0, 45)]
    cps: list[tuple[float, float]] = []
    for i, c in enumerate(corners):
        d = corners[(i + 1) % len(corners)]
        cps += [c, c, c]
        cps += [(c[0] + s * (d[0] - c[0]), c[1] + s * (d[1] - c[1]))
                for s in np.linspace(0, 1, per_edge + 2)[1:-1]]
    cps.append(corners[0])
    msp = doc.modelspace()
    msp.add_open_spline(cps, degree=3, dxfattribs={"layer": "LINK-1"})
    msp.add_circle((20, 20), 4, dxfattribs={"layer": "LINK-1"})
    doc.saveas(path)
    return path


def counted_solve(part, monkeypatch) -> tuple[object, int]:
    """Solve, counting the outline samples the tolerance walk evaluates."""
    seen = [0]
    walk, on = tolerance._Geometry.walk, tolerance._Geometry.wrenches_on

    def add(n: int) -> None:
        seen[0] += n
        if seen[0] > CAP:
            raise AssertionError(f"the tolerance walk evaluated more than {CAP} samples")

    def counting_walk(self, *args):
        out = walk(self, *args)
        add(len(out.d))
        return out

    def counting_on(self, end, piece, local):
        add(len(local))
        return on(self, end, piece, local)

    monkeypatch.setattr(tolerance._Geometry, "walk", counting_walk)
    monkeypatch.setattr(tolerance._Geometry, "wrenches_on", counting_on)
    return solve(part, FAST), seen[0]


@pytest.mark.parametrize("per_edge", [5, 200])
def test_a_spline_contour_costs_what_its_length_costs(tmp_path, monkeypatch, per_edge):
    part = load_part(spline_plate(tmp_path / "plate.dxf", per_edge), ImportSettings())
    assert [type(p) for p in part.links[0].outer.pieces] == [Curve]  # one piece
    result, samples = counted_solve(part, monkeypatch)
    assert samples <= CAP
    assert all(sum(lc.tolerance_mm) > 0 for lc in result.locators)
    check_intervals(result)  # every placement inside the intervals keeps Q1 >= alpha Q1*


def test_a_finer_spline_does_not_cost_more(tmp_path, monkeypatch):
    coarse = load_part(spline_plate(tmp_path / "coarse.dxf", 5), ImportSettings())
    fine = load_part(spline_plate(tmp_path / "fine.dxf", 200), ImportSettings())
    assert len(fine.links[0].outer.pieces[0].points) > 3 * len(
        coarse.links[0].outer.pieces[0].points)
    _, n_coarse = counted_solve(coarse, monkeypatch)
    _, n_fine = counted_solve(fine, monkeypatch)
    assert n_fine <= 1.5 * n_coarse, (n_coarse, n_fine)
