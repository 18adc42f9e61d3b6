"""delcheck.strategies generate what they claim, checked exactly with the oracle's Fractions."""

from __future__ import annotations

import subprocess
import sys
from fractions import Fraction
from itertools import combinations

import numpy as np
import oracle as o
import pytest
from hypothesis import Phase, find, given, settings
from hypothesis import strategies as st

from delcheck import strategies as ds

# An example that shows the strategy can draw something, found without shrinking it (slow here).
ANY = settings(phases=[Phase.generate], database=None, max_examples=200)


def shape_ok(points):
    assert isinstance(points, np.ndarray) and points.dtype == np.float64
    assert points.ndim == 2 and points.shape[1] == 2 and np.isfinite(points).all()


def not_all_collinear(points):
    P = sorted(set(map(tuple, o.exact_points(points))))
    return len(P) >= 3 and any(o.orient(P[0], P[1], r) != 0 for r in P[2:])


def rings_around(points, centre):
    """{exact squared distance from centre: number of points}."""
    cx, cy = Fraction(centre[0]), Fraction(centre[1])
    counts = {}
    for x, y in o.exact_points(points):
        d = (x - cx) ** 2 + (y - cy) ** 2
        counts[d] = counts.get(d, 0) + 1
    return counts


@given(ds.repeated_points())
def test_repeated_points_repeat_bit_for_bit(points):
    shape_ok(points)
    rows = [tuple(r) for r in points.view(np.uint64).reshape(-1, 2).tolist()]
    assert len(set(rows)) < len(rows)  # the very same bits, not just equal values
    assert not_all_collinear(points)


@given(ds.collinear_runs(max_runs=2, max_run_length=6))
def test_collinear_runs_hold_three_exactly_collinear_points(points):
    shape_ok(points)
    assert (points == np.round(points)).all()
    assert any(o.orient(*triple) == 0 for triple in combinations(points.tolist(), 3))
    assert not_all_collinear(points)
    assert len(np.unique(points, axis=0)) == len(points)


@given(st.data())
def test_cocircular_rings_are_exactly_cocircular(data):
    centre = data.draw(st.tuples(st.integers(-(10**6), 10**6), st.integers(-(10**6), 10**6)))
    points = data.draw(ds.cocircular_rings(centre=centre))
    shape_ok(points)
    rings = rings_around(points, centre)
    assert rings.get(0, 0) <= 1  # the centre, at most once
    for d, count in rings.items():
        assert d == 0 or (count >= 4 and d.denominator == 1 and int(d) in {r * r for r in ds.RING_RADII})
    # Any four points of one ring are cocircular for the oracle's in-circle test too.
    for d in rings:
        ring = [
            p for p in points.tolist() if (Fraction(p[0]) - centre[0]) ** 2 + (Fraction(p[1]) - centre[1]) ** 2 == d
        ]
        if d:
            assert all(o.incircle(ring[0], ring[1], ring[2], q) == 0 for q in ring[3:])


@given(ds.cocircular_rings(centre=(7, -3), with_centre=True))
def test_cocircular_rings_draw_the_centre_as_a_point_when_asked(points):
    assert rings_around(points, (7, -3))[0] == 1


@given(ds.integer_grids())
def test_integer_grids_are_lattice_points(points):
    shape_ok(points)
    assert (points == np.round(points)).all()
    lo = points.min(axis=0)
    assert ((points - lo) < 8).all() and len(np.unique(points, axis=0)) == len(points)
    assert not_all_collinear(points)


@pytest.mark.parametrize("q", [3, 10, 50])
def test_snapped_grids_are_i_over_q(q):
    @settings(max_examples=20)
    @given(ds.snapped_grids(denominators=(q,)))
    def run(points):
        shape_ok(points)
        for x in points.reshape(-1).tolist():
            i = round(x * q)
            assert 0 <= i <= q and x == i / q  # the correctly rounded quotient, as snapping gives
        assert len(np.unique(points, axis=0)) == len(points)
        assert not_all_collinear(points)

    run()


def test_snapped_grids_keep_snap_collisions_when_asked():
    points = find(
        ds.snapped_grids(denominators=(3,), unique=False), lambda p: len(np.unique(p, axis=0)) < len(p), settings=ANY
    )
    assert len(np.unique(points, axis=0)) < len(points)


@given(ds.tiny_coordinates(ds.cocircular_rings(centre=(0, 0), max_rings=1, with_centre=False)))
def test_tiny_coordinates_keep_cocircularity_exactly(points):
    shape_ok(points)
    assert np.abs(points).max() <= 2.0**-100
    nonzero = np.abs(points[points != 0])
    assert (nonzero >= np.finfo(np.float64).tiny).all()  # normal floats: nothing rounded away
    assert len(rings_around(points, (0, 0))) == 1  # one ring about the origin, still exactly
    assert all(o.incircle(points[0], points[1], points[2], q) == 0 for q in points[3:])


@given(ds.huge_coordinates(ds.cocircular_rings(max_rings=1, with_centre=False)))
def test_huge_coordinates_keep_cocircularity_exactly(points):
    shape_ok(points)
    assert np.abs(points).max() >= 2.0**40
    assert all(o.incircle(points[0], points[1], points[2], q) == 0 for q in points[3:])


@given(ds.huge_coordinates(ds.collinear_runs(max_runs=1, max_run_length=5)))
def test_huge_coordinates_keep_collinearity_exactly(points):
    shape_ok(points)
    assert any(o.orient(*triple) == 0 for triple in combinations(points.tolist(), 3))
    assert not_all_collinear(points)


def test_huge_coordinates_draw_both_kinds():
    base = ds.integer_grids(max_side=3)
    assert np.abs(find(ds.huge_coordinates(base), lambda p: np.abs(p).max() > 2.0**200, settings=ANY)).max() < np.inf
    moved = find(ds.huge_coordinates(base), lambda p: np.abs(p).max() < 2.0**53, settings=ANY)
    assert (moved == np.round(moved)).all() and moved.min() >= 2.0**40


@given(ds.degenerate_points())
def test_degenerate_points_have_a_triangulation(points):
    shape_ok(points)
    assert not_all_collinear(points)


def test_without_hypothesis_the_import_error_says_so():
    code = (
        "import sys\n"
        "sys.modules['hypothesis'] = None  # as if not installed\n"
        "try:\n"
        "    import delcheck.strategies\n"
        "except ImportError as exc:\n"
        "    print(exc)\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "delcheck.strategies needs hypothesis: pip install hypothesis"
