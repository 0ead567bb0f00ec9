"""Load check: the LP answer agrees with an independent closed form, and the
worst unit load needs exactly 1 / Qinf."""

from __future__ import annotations

import numpy as np
import pytest
from common import SEARCH

from fixturegen import solve
from fixturegen.mechanics import min_peak_forces, qinf
from fixturegen.options import LoadSpec
from fixturegen.testing import bar_chain, plate_with_hole, random_chain

PARTS = {"plate": plate_with_hole, "bar_chain2": lambda: bar_chain(2),
         "bar_chain4": lambda: bar_chain(4),
         "random3": lambda: random_chain(3, np.random.default_rng(7))}


def peak_by_null_space(W: np.ndarray, load: np.ndarray) -> tuple[np.ndarray, float]:
    """For k = m + 1 the forces are ``f = f_p + t lambda0`` (1-D null space of
    W^T, lambda0 > 0 for force closure); every f_i grows with t, so the least
    peak is at the smallest t with f >= 0."""
    f_p = np.linalg.lstsq(W.T, -load, rcond=None)[0]
    lam0 = np.linalg.svd(W.T)[2][-1]
    lam0 = lam0 * np.sign(lam0.sum())
    assert np.all(lam0 > 0)
    t = np.max(-f_p / lam0)
    f = f_p + t * lam0
    return f, float(f.max())


@pytest.fixture(scope="module", params=list(PARTS))
def solved(request):
    return solve(PARTS[request.param](), SEARCH)


def test_lp_agrees_with_null_space_on_random_loads(solved):
    W = solved.wrenches()
    rng = np.random.default_rng(0)
    for load in rng.normal(size=(50, W.shape[1])):
        f, peak = min_peak_forces(W, load)
        f_ref, peak_ref = peak_by_null_space(W, load)
        assert peak == pytest.approx(peak_ref, rel=1e-6, abs=1e-9)
        assert np.allclose(W.T @ f, -load, atol=1e-7)
        assert f.min() >= -1e-9


def test_worst_unit_load_needs_one_over_qinf(solved):
    W = solved.wrenches()
    q = qinf(W)
    check = solved.load_check
    assert check is not None and check.worst_case
    assert np.linalg.norm(check.load) == pytest.approx(1.0)
    assert check.max_force == pytest.approx(1.0 / q, rel=1e-6)
    assert peak_by_null_space(W, np.array(check.load))[1] == pytest.approx(1.0 / q, rel=1e-6)
    rng = np.random.default_rng(1)
    loads = rng.normal(size=(3000, W.shape[1]))
    loads /= np.linalg.norm(loads, axis=1, keepdims=True)
    peaks = np.array([peak_by_null_space(W, v)[1] for v in loads])
    assert peaks.max() <= 1.0 / q * (1 + 1e-9)


def test_configured_load_and_the_locator_that_carries_most():
    part = bar_chain(3)
    spec = LoadSpec(force=(12.0, -30.0), moment=450.0, hinge_moments=(80.0, -20.0))
    res = solve(part, SEARCH.with_changes(load=spec))
    rho = res.torque_scale
    load = np.array([12.0, -30.0, 450.0 / rho, 80.0 / rho, -20.0 / rho])
    check = res.load_check
    assert not check.worst_case
    assert np.allclose(check.load, load)
    f_ref, peak_ref = peak_by_null_space(res.wrenches(), load)
    assert check.max_force == pytest.approx(peak_ref, rel=1e-6)
    assert np.allclose(check.forces, f_ref, atol=1e-6 * peak_ref)
    assert check.max_locator == res.locators[int(np.argmax(f_ref))].id
    assert [lc.force for lc in res.locators] == pytest.approx(list(check.forces))
    doc = res.to_json()["load_check"]
    assert doc["max_locator"] == check.max_locator
    assert doc["max_force"] == pytest.approx(peak_ref, rel=1e-5)
