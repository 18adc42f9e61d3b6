"""Shared test configuration: hypothesis profiles and small fixtures.

The "ci" profile (no deadline, a moderate number of examples) is registered
and loaded by default; choose another with ``HYPOTHESIS_PROFILE=dev`` (fewer
examples) or ``HYPOTHESIS_PROFILE=thorough`` (many more).
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, settings

# Make the helper modules (oracle, meshgen) importable however pytest is run.
sys.path.insert(0, str(Path(__file__).resolve().parent))

settings.register_profile(
    "ci",
    deadline=None,
    max_examples=40,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
    print_blob=True,
)
settings.register_profile("dev", parent=settings.get_profile("ci"), max_examples=10)
settings.register_profile("thorough", parent=settings.get_profile("ci"), max_examples=500)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "ci"))


@pytest.fixture
def square():
    """The unit square split along (0, 2): exactly cocircular, Delaunay."""
    return (
        np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]),
        np.array([[0, 1, 2], [0, 2, 3]], dtype=np.int64),
    )


@pytest.fixture
def kite():
    """A convex quad in general position split along its long diagonal: not Delaunay."""
    return (
        np.array([[0.0, 0.0], [4.0, -1.0], [8.0, 0.0], [4.0, 1.0]]),
        np.array([[0, 1, 2], [0, 2, 3]], dtype=np.int64),
    )


@pytest.fixture(autouse=True)
def _not_inside_github_actions(monkeypatch):
    """Tests expect text output by default: under GitHub Actions (GITHUB_ACTIONS=true) verify speaks annotations."""
    monkeypatch.delenv("GITHUB_ACTIONS", raising=False)
