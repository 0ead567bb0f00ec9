"""Random outlines survive the trip through a DXF file: split into LINE and
ARC pieces, shuffled, reversed, in any units and DXF version."""

from __future__ import annotations

import math
import random

import ezdxf
import numpy as np
import pytest
import shapely
from ezdxf.math import bulge_to_arc
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from fixturegen.importers.dxf import DxfImporter

UNITS = {"mm": (4, 1.0), "cm": (5, 10.0), "inch": (1, 25.4), "m": (6, 1000.0)}


def _segment_area(p, q, b) -> float:
    """Signed area a bulge adds to a counter-clockwise polygon (outward for b > 0)."""
    theta = 4 * math.atan(abs(b))
    c = math.dist(p, q)
    r = c / (2 * math.sin(theta / 2))
    return math.copysign(0.5 * r * r * (theta - math.sin(theta)), b)


@st.composite
def outlines(draw):
    n = draw(st.integers(5, 12))
    jitter = draw(st.lists(st.floats(-0.3, 0.3), min_size=n, max_size=n))
    angles = [2 * math.pi * (k + j) / n for k, j in enumerate(jitter)]  # star-shaped about 0
    radii = draw(st.lists(st.floats(40, 90), min_size=n, max_size=n))
    bulges = draw(st.lists(st.one_of(st.just(0.0), st.floats(0.02, 0.12),
                                     st.floats(-0.12, -0.02)), min_size=n, max_size=n))
    pts = [(r * math.cos(a), r * math.sin(a)) for a, r in zip(angles, radii, strict=True)]
    return pts, bulges


@settings(max_examples=25, deadline=None, database=None,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])
@given(outlines(), st.sampled_from(["R12", "R2000", "R2018"]), st.sampled_from(sorted(UNITS)),
       st.integers(0, 2**16))
def test_roundtrip_area_and_hinge(tmp_path, shape, version, units, seed):
    pts, bulges = shape
    n = len(pts)
    ring = shapely.Polygon(pts)
    flat = []  # an independent flattening, only to skip outlines that cross themselves
    for i in range(n):
        p, q, b = np.array(pts[i]), np.array(pts[(i + 1) % n]), bulges[i]
        if b:
            c, a0, a1, r = bulge_to_arc(p, q, b)
            a1 = a1 if a1 > a0 else a1 + 2 * math.pi
            t = np.linspace(a0, a1, 33)[:-1] if b > 0 else np.linspace(a1, a0, 33)[:-1]
            flat.extend(zip(c[0] + r * np.cos(t), c[1] + r * np.sin(t), strict=True))
        else:
            flat.append(tuple(p))
    assume(shapely.Polygon(flat).is_valid)
    exact = ring.area + sum(_segment_area(pts[i], pts[(i + 1) % n], bulges[i])
                            for i in range(n) if bulges[i])
    code, mm = UNITS[units]
    f = 1.0 / mm  # drawing units per mm
    rng = random.Random(seed)
    doc = ezdxf.new(version)
    doc.header["$INSUNITS"] = code
    msp = doc.modelspace()
    pieces = list(range(n))
    rng.shuffle(pieces)
    for i in pieces:
        p = np.array(pts[i]) * f
        q = np.array(pts[(i + 1) % n]) * f
        if rng.random() < 0.5:
            p, q, b = q, p, -bulges[i]
        else:
            b = bulges[i]
        if b:
            c, a0, a1, r = bulge_to_arc(p, q, b)
            msp.add_arc(c, r, math.degrees(a0), math.degrees(a1), dxfattribs={"layer": "LINK-A"})
        else:
            msp.add_line(p, q, dxfattribs={"layer": "LINK-A"})
    # a second link overlapping the first round the origin, hinged there
    msp.add_polyline2d([(-15 * f, -6 * f), (150 * f, -6 * f), (150 * f, 6 * f), (-15 * f, 6 * f)],
                       close=True, dxfattribs={"layer": "LINK-B"})
    msp.add_point((0, 0), dxfattribs={"layer": "HINGE"})
    file = tmp_path / f"prop_{version}_{units}.dxf"
    doc.saveas(file)
    part = DxfImporter().load(file)
    by_name = {lk.name: lk for lk in part.links}
    scale = mm if version != "R12" else 1.0  # R12 has no $INSUNITS: read as mm
    assert by_name["LINK-A"].area * (1.0 if version != "R12" else mm * mm) == pytest.approx(
        exact, rel=1e-4)
    assert part.unit_scale == pytest.approx(scale)
    assert part.hinge_points == pytest.approx(np.zeros((1, 2)), abs=1e-9)
    assert part.links[0].area >= part.links[1].area
