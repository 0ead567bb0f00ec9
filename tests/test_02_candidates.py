"""Candidate contacts: density, normals from the pieces, corners, holes."""

from __future__ import annotations

import numpy as np
import shapely

from fixturegen import SolveOptions
from fixturegen.candidates import sample_candidates
from fixturegen.model import Arc
from fixturegen.testing import bar_chain, plate_with_hole

NO_PINS = SolveOptions(check_pins=False)


def test_a_100_mm_part_gets_at_least_1000_candidates():
    plate = plate_with_hole()
    scale = 100.0 / plate.size
    part = plate.transformed(scale * np.eye(2))
    cand, _ = sample_candidates(part, SolveOptions())
    assert len(cand) >= 1000


def test_no_candidate_near_a_sharp_corner():
    part = plate_with_hole()
    cand, filt = sample_candidates(part, NO_PINS)
    corners = np.array(part.links[0].polygon.exterior.coords)
    d = np.linalg.norm(cand.points[:, None, :] - corners[None], axis=2).min(axis=1)
    assert filt.corner_clear > 0
    assert d.min() >= filt.corner_clear * 0.999
    # and the candidates do reach close to the corners (the rule is not over-eager)
    assert d.min() <= filt.corner_clear + filt.spacing


def test_normals_point_into_the_material_and_are_exact_on_arcs():
    part = plate_with_hole()
    cand, _ = sample_candidates(part, NO_PINS.with_changes(use_holes=True))
    poly = part.links[0].polygon
    inside = shapely.contains_xy(poly, *(cand.points + 0.05 * cand.normals).T)
    outside = shapely.contains_xy(poly, *(cand.points - 0.05 * cand.normals).T)
    assert inside.all() and not outside.any()
    on_hole = cand.loop == 1
    assert on_hole.any()
    radial = cand.points[on_hole] - np.array([15.0, 15.0])
    radial /= np.linalg.norm(radial, axis=1, keepdims=True)
    # into the material of a hole's rim = away from the hole's centre, exactly
    np.testing.assert_allclose(cand.normals[on_hole], radial, atol=1e-12)


def test_arc_ends_of_bars_have_radial_normals():
    part = bar_chain(1)
    loop = part.links[0].outer
    cand, _ = sample_candidates(part, NO_PINS)
    for k, piece in enumerate(loop.pieces):
        if not isinstance(piece, Arc):
            continue
        sel = (cand.s >= loop.offsets[k]) & (cand.s < loop.offsets[k + 1])
        towards = piece.center - cand.points[sel]
        towards /= np.linalg.norm(towards, axis=1, keepdims=True)
        np.testing.assert_allclose(cand.normals[sel], towards, atol=1e-12)


def test_hinge_holes_never_other_holes_only_when_configured():
    part = bar_chain(3)
    assert all(part.hinge_holes(i) for i in range(part.n))
    for use in (False, True):
        cand, _ = sample_candidates(part, NO_PINS.with_changes(use_holes=use))
        for i in range(part.n):
            on = set(np.unique(cand.loop[cand.link == i]).tolist())
            assert on.isdisjoint(part.hinge_holes(i))
    plate = plate_with_hole()
    assert (sample_candidates(plate, NO_PINS)[0].loop == 0).all()
    assert (sample_candidates(plate, NO_PINS.with_changes(use_holes=True))[0].loop == 1).any()
