"""Hypothesis strategies for the point sets that break triangulators.

Each strategy draws a float64 array of shape ``(n, 2)`` in shuffled order
(insertion order matters to incremental and sweep-line codes), with at
least three points not on one line, so that a 2D triangulation exists:

- :func:`repeated_points`: exact copies of some points;
- :func:`collinear_runs`: several runs of exactly collinear points;
- :func:`cocircular_rings`: concentric rings of exactly cocircular points;
- :func:`integer_grids`: subsets of an integer lattice (cocircular squares,
  collinear rows, columns and diagonals everywhere);
- :func:`snapped_grids`: points snapped to a 1/q grid, as GIS and survey data
  are: ``i / q`` is not a binary fraction, so nearly cocircular quadruples
  abound that are not exactly cocircular;
- :func:`tiny_coordinates`, :func:`huge_coordinates`: any of these scaled by
  a power of two to near the float range's ends, or moved far from the
  origin, exactly, so every orientation and in-circle sign is kept;
- :func:`degenerate_points`: any one of them.

The degeneracies are exact (integer coordinates, Pythagorean lattice points,
power-of-two scaling), not approximate. Use them with
:mod:`delcheck.testing`::

    from hypothesis import given
    from scipy.spatial import Delaunay
    from delcheck import strategies
    from delcheck.testing import assert_delaunay

    @given(strategies.snapped_grids())
    def test_qhull_is_delaunay(points):
        assert_delaunay(Delaunay(points))

This module needs hypothesis (``pip install hypothesis``); without it,
importing it raises :class:`ImportError`.

>>> from hypothesis import given
>>> from hypothesis import settings
>>> @settings(max_examples=10)
... @given(cocircular_rings(centre=(0, 0), max_rings=1, with_centre=False))
... def test_on_one_circle(ring):  # x^2 + y^2 is one of RING_RADII squared, for every point
...     assert len(set((ring ** 2).sum(axis=1).tolist())) == 1
>>> test_on_one_circle()
"""

from __future__ import annotations

import functools
import math

import numpy as np

try:
    from hypothesis import assume
    from hypothesis import strategies as st
except ImportError as exc:  # pragma: no cover - the test extra has hypothesis
    raise ImportError("delcheck.strategies needs hypothesis: pip install hypothesis") from exc

from .predicates import orient2d

__all__ = [
    "repeated_points",
    "collinear_runs",
    "cocircular_rings",
    "integer_grids",
    "snapped_grids",
    "tiny_coordinates",
    "huge_coordinates",
    "degenerate_points",
    "RING_RADII",
]

# Radii r with many integer points on x^2 + y^2 = r^2 (products of primes 4k+1):
# 12, 20, 36, 60, 108 and 180 lattice points.
RING_RADII = (5, 25, 65, 325, 1105, 5525)

# Keeps brute-force references (tests/oracle.py) fast on every drawn set.
_MAX_POINTS = 60

_unit_floats = st.floats(-1.0, 1.0, allow_nan=False, allow_infinity=False, allow_subnormal=False)


def _not_all_collinear(points: np.ndarray) -> bool:
    """At least three distinct points not on one line, exactly."""
    distinct = np.unique(points, axis=0)
    if len(distinct) < 3:
        return False
    a = np.broadcast_to(distinct[0], distinct.shape)
    b = np.broadcast_to(distinct[1], distinct.shape)
    return bool((orient2d(a, b, distinct) != 0).any())


@st.composite
def _shuffled(draw, points: np.ndarray) -> np.ndarray:
    order = draw(st.permutations(range(len(points))))
    return np.ascontiguousarray(points[list(order)], dtype=np.float64)


def _finish(strategy):
    """Valid (not all collinear) and shuffled."""
    return strategy.filter(_not_all_collinear).flatmap(_shuffled)


def repeated_points(*, min_distinct: int = 3, max_distinct: int = 30, max_copies: int = 3):
    """Random points in [-1, 1]^2 of which some appear two or more times, bit for bit.

    Parameters
    ----------
    min_distinct, max_distinct : int
        How many distinct points.
    max_copies : int
        At most this many extra copies of each repeated point.

    Returns
    -------
    SearchStrategy of ndarray, shape (n, 2)
        At least one point occurs twice or more.
    """

    @st.composite
    def build(draw):
        base = draw(
            st.lists(st.tuples(_unit_floats, _unit_floats), min_size=min_distinct, max_size=max_distinct, unique=True)
        )
        base = np.array(base, dtype=np.float64) + 0.0  # -0.0 and 0.0 are one point
        repeated = draw(st.lists(st.integers(0, len(base) - 1), min_size=1, max_size=min(len(base), 10), unique=True))
        copies = [base[i] for i in repeated for _ in range(draw(st.integers(1, max_copies)))]
        return np.concatenate([base, np.array(copies)])

    return _finish(build())


def collinear_runs(*, max_runs: int = 3, max_run_length: int = 12, max_coordinate: int = 1000):
    """Runs of three or more exactly collinear integer points, and a few points off them.

    Each run is ``p + t * d`` for integer ``p``, a small integer direction
    ``d`` and distinct integers ``t``, so collinear exactly; runs may cross,
    and may lie on the convex hull.

    Parameters
    ----------
    max_runs, max_run_length : int
    max_coordinate : int
        Bound on the start points' coordinates.

    Returns
    -------
    SearchStrategy of ndarray, shape (n, 2)
        Integer-valued coordinates; the first run has at least three points.
    """
    coordinate = st.integers(-max_coordinate, max_coordinate)
    step = st.integers(-4, 4)

    @st.composite
    def run(draw):
        start = np.array([draw(coordinate), draw(coordinate)])
        direction = draw(st.tuples(step, step).filter(lambda d: d != (0, 0)))
        ts = draw(
            st.lists(st.integers(-max_run_length, max_run_length), min_size=3, max_size=max_run_length, unique=True)
        )
        return start + np.outer(ts, direction)

    @st.composite
    def build(draw):
        runs = draw(st.lists(run(), min_size=1, max_size=max_runs))
        others = draw(st.lists(st.tuples(coordinate, coordinate), min_size=1, max_size=5))
        points = np.concatenate(runs + [np.array(others)]).astype(np.float64)
        return np.unique(points, axis=0)

    return _finish(build())


@functools.cache
def _lattice_circle(radius: int) -> np.ndarray:
    """Every integer point on x^2 + y^2 = radius^2, counter-clockwise from (radius, 0)."""
    quarter = [
        (x, math.isqrt(radius * radius - x * x))
        for x in range(radius + 1)
        if math.isqrt(radius * radius - x * x) ** 2 == radius * radius - x * x
    ]
    points = {(sx * x, sy * y) for x, y in quarter for sx in (1, -1) for sy in (1, -1)}
    return np.array(sorted(points, key=lambda p: math.atan2(p[1], p[0]) % (2 * math.pi)), dtype=np.int64)


def cocircular_rings(*, max_rings: int = 3, centre=None, with_centre=None, max_per_ring: int = 20):
    """Concentric rings of integer points, each exactly cocircular.

    A ring is four or more of the integer points on ``x^2 + y^2 = r^2``
    (``r`` in :data:`RING_RADII`), moved to an integer centre; rings share
    the centre, and the centre itself may be a point too.

    Parameters
    ----------
    max_rings : int
    centre : (int, int), optional
        The common centre; drawn when not given.
    with_centre : bool, optional
        Whether the centre is one of the points; drawn when not given.
    max_per_ring : int
        At most this many points of each ring.

    Returns
    -------
    SearchStrategy of ndarray, shape (n, 2)
        Integer-valued coordinates.
    """

    @st.composite
    def build(draw):
        c = (
            centre
            if centre is not None
            else draw(st.tuples(st.integers(-(10**6), 10**6), st.integers(-(10**6), 10**6)))
        )
        radii = draw(st.lists(st.sampled_from(RING_RADII), min_size=1, max_size=max_rings, unique=True))
        parts = []
        for r in radii:
            circle = _lattice_circle(r)
            chosen = draw(
                st.lists(
                    st.integers(0, len(circle) - 1), min_size=4, max_size=min(max_per_ring, len(circle)), unique=True
                )
            )
            parts.append(circle[chosen])
        centre_is_a_point = draw(st.booleans()) if with_centre is None else with_centre
        if centre_is_a_point:
            parts.append(np.zeros((1, 2), dtype=np.int64))
        return (np.concatenate(parts) + np.asarray(c, dtype=np.int64)).astype(np.float64)

    return _finish(build())


def integer_grids(*, max_side: int = 8):
    """An integer lattice ``kx`` by ``ky`` with some points left out, at an integer offset.

    Returns
    -------
    SearchStrategy of ndarray, shape (n, 2)
        Integer-valued coordinates, at least 2 by 2 lattice points.
    """

    @st.composite
    def build(draw):
        kx, ky = draw(st.integers(2, max_side)), draw(st.integers(2, max_side))
        offset = np.array(draw(st.tuples(st.integers(-(10**6), 10**6), st.integers(-(10**6), 10**6))))
        grid = np.stack(np.meshgrid(np.arange(kx), np.arange(ky), indexing="ij"), axis=-1).reshape(-1, 2)
        dropped = draw(st.lists(st.integers(0, len(grid) - 1), max_size=len(grid) // 2, unique=True))
        return (np.delete(grid, dropped, axis=0) + offset).astype(np.float64)

    return _finish(build())


def snapped_grids(*, denominators=(3, 10, 50, 100, 1000), max_size: int = _MAX_POINTS, unique: bool = True):
    """Points of [0, 1]^2 snapped to a 1/q grid: coordinates ``i / q`` (correctly rounded).

    Parameters
    ----------
    denominators : sequence of int
        The grid spacings ``1/q`` drawn from.
    max_size : int
    unique : bool
        Snap collisions removed (default); with False, they are kept as
        repeated points, as in survey data.

    Returns
    -------
    SearchStrategy of ndarray, shape (n, 2)
        Every coordinate is ``float(i) / q`` for an integer ``0 <= i <= q``
        and one ``q`` per set.
    """

    @st.composite
    def build(draw):
        q = draw(st.sampled_from(tuple(denominators)))
        ij = np.array(draw(st.lists(st.tuples(st.integers(0, q), st.integers(0, q)), min_size=3, max_size=max_size)))
        points = ij.astype(np.float64) / q
        return np.unique(points, axis=0) if unique else points

    return _finish(build())


def _base(points):
    return degenerate_points(scaled=False) if points is None else points


def _scale(points: np.ndarray, exponent: int) -> np.ndarray:
    return np.ldexp(points, exponent) + 0.0


def tiny_coordinates(points=None, *, min_exponent: int = -1000):
    """Point sets scaled by ``2**-k`` so that their largest coordinate is tiny, exactly.

    Parameters
    ----------
    points : SearchStrategy, optional
        The sets to scale; by default the other degenerate strategies.
    min_exponent : int
        The largest coordinate's binary exponent is drawn from
        ``[min_exponent, -100]``; the scale never pushes a coordinate below
        the normal range, so the scaling is exact (every predicate's sign is kept).

    Returns
    -------
    SearchStrategy of ndarray, shape (n, 2)
    """

    @st.composite
    def build(draw):
        p = draw(_base(points))
        nonzero = np.abs(p[p != 0])
        top, bottom = np.frexp(nonzero.max())[1], np.frexp(nonzero.min())[1]
        # The lowest bit of the smallest coordinate must stay >= 2**-1022 (normal): exact.
        lowest_top = max(min_exponent, top - bottom - 968)
        assume(lowest_top <= -100)  # else no exact scaling makes this set tiny
        return _scale(p, draw(st.integers(lowest_top, -100)) - top)

    return build()


def huge_coordinates(points=None, *, max_exponent: int = 1020):
    """Point sets scaled by ``2**k`` to near the float range's top, or moved far from the origin, exactly.

    Scaled: the largest coordinate's binary exponent is drawn from ``[100,
    max_exponent]``, where the in-circle determinant's terms (fourth powers)
    overflow float64. Moved: integer-valued sets shifted by integers so that
    every coordinate is in ``[2**40, 2**52)``, where coordinate differences
    are tiny beside the coordinates. Both are exact, so every predicate's
    sign is kept.

    Parameters
    ----------
    points : SearchStrategy, optional
        The sets to transform; by default the other degenerate strategies.
    max_exponent : int

    Returns
    -------
    SearchStrategy of ndarray, shape (n, 2)
    """

    @st.composite
    def build(draw):
        p = draw(_base(points))
        top = np.frexp(np.abs(p).max())[1]
        span = int(np.abs(p).max())
        if (p == np.round(p)).all() and span < 2**40 and draw(st.booleans()):
            shifts = st.integers(2**40 + span, 2**52 - span - 1)  # every coordinate in [2**40, 2**52)
            return p + np.array([draw(shifts), draw(shifts)], dtype=np.float64)
        return _scale(p, draw(st.integers(100, max_exponent)) - top)

    return build()


def degenerate_points(*, scaled: bool = True):
    """Any of this module's point sets, tiny and huge coordinates included unless ``scaled=False``.

    Returns
    -------
    SearchStrategy of ndarray, shape (n, 2)
    """
    plain = st.one_of(repeated_points(), collinear_runs(), cocircular_rings(), integer_grids(), snapped_grids())
    if not scaled:
        return plain
    return st.one_of(plain, tiny_coordinates(plain), huge_coordinates(plain))
