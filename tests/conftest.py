"""Fixtures shared by the test modules (the values they build on are in
common.py)."""

from __future__ import annotations

import pytest
from common import SAMPLE_FILES, SEARCH, load_sample

from fixturegen import solve


@pytest.fixture(scope="session", params=SAMPLE_FILES, ids=[p.stem for p in SAMPLE_FILES])
def sample_path(request):
    """Each good sample drawing in turn."""
    return request.param


@pytest.fixture(scope="session")
def sample_result(sample_path):
    """Each sample solved with the SEARCH settings, once for the whole session
    (the pin and the tolerance tests check the same results)."""
    return solve(load_sample(sample_path), SEARCH)
