"""The defects of scipy's Qhull that docs/testing.md shows delcheck.strategies and delcheck.testing finding.

The reference is the oracle on Qhull's own output. If a later scipy no longer
has a defect, its test fails here, and docs/testing.md must say so.
"""

from __future__ import annotations

import numpy as np
import oracle as o
import pytest
from hypothesis import Phase, find, settings
from scipy.spatial import Delaunay

from delcheck import strategies as ds
from delcheck.testing import assert_delaunay

# Deterministic searches, no shrinking (the assertion, not the smallest case, is under test).
SEARCH = settings(derandomize=True, database=None, phases=[Phase.generate], max_examples=300)


def qhull_output_is_not_delaunay(points) -> bool:
    """The oracle's verdict on Qhull's triangulation of ``points`` (False when Qhull refuses them)."""
    try:
        d = Delaunay(points)
    except Exception:  # QhullError: another defect, not one a checker of its output can see
        return False
    return not o.is_delaunay(points, d.simplices)


def test_four_points_of_a_third_grid():
    # Cocircular in the reals, not as floats: Qhull takes the diagonal that is not Delaunay.
    pts = np.array([[0.0, 1 / 3], [1 / 3, 0.0], [1 / 3, 1.0], [2 / 3, 0.0]])
    d = Delaunay(pts)
    (failing,) = o.non_delaunay_edges(pts, d.simplices)
    with pytest.raises(AssertionError) as info:
        assert_delaunay(d)
    (i, j), _ = failing
    assert f"edge {i}-{j}: {i} ({float(pts[i][0])!r}, {float(pts[i][1])!r})" in str(info.value)


def test_a_unit_grid_far_from_the_origin_loses_points():
    # A 3 x 3 grid of 1 m spacing at UTM-like coordinates (easting 500000, northing 10000000).
    pts = np.stack(np.meshgrid(np.arange(3.0), np.arange(3.0), indexing="ij"), axis=-1).reshape(-1, 2)
    pts += [500000.0, 10000000.0]
    d = Delaunay(pts)
    unused = o.unused_points(pts, d.simplices)
    assert unused and not o.non_delaunay_edges(pts, d.simplices)
    with pytest.raises(AssertionError) as info:
        assert_delaunay(d)
    message = str(info.value)
    assert f"unused_points (warning): {len(unused)} points are used by no triangle" in message
    assert f"{unused[0]} ({float(pts[unused[0]][0])!r}, {float(pts[unused[0]][1])!r})" in message


@pytest.mark.parametrize(
    "strategy", [ds.snapped_grids(), ds.huge_coordinates(ds.integer_grids())], ids=["snapped_grids", "huge_coordinates"]
)
def test_the_strategies_find_a_defect(strategy):
    points = find(strategy, qhull_output_is_not_delaunay, settings=SEARCH)
    with pytest.raises(AssertionError, match="not Delaunay"):
        assert_delaunay(Delaunay(points))
