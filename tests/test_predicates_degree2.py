"""The degree-2 predicates of delcheck.predicates (indiametral, compare_lengths) against Fractions.

Each reference below is the predicate's contract written out in exact rational
arithmetic with the midpoint form where the contract states one; no delcheck
code is used for the expected signs. The inputs sit on the decision boundary
(points computed on a circle, lengths one ulp apart, offsets far below the
rounding of a coordinate), where a plain float evaluation often errs.
"""

from __future__ import annotations

import math
from fractions import Fraction

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from delcheck import predicates as P


def _sgn(v):
    return (v > 0) - (v < 0)


def ref_diametral(a, b, c):
    """+1 inside the circle with diameter ab, 0 on, -1 outside: |c - M| against |a - M|."""
    ax, ay, bx, by, cx, cy = (Fraction(float(v)) for v in (*a, *b, *c))
    mx, my = (ax + bx) / 2, (ay + by) / 2
    return _sgn(((ax - mx) ** 2 + (ay - my) ** 2) - ((cx - mx) ** 2 + (cy - my) ** 2))


def ref_lengths(a, b, c, d, weight=1):
    ax, ay, bx, by, cx, cy, dx, dy = (Fraction(float(v)) for v in (*a, *b, *c, *d))
    return _sgn(Fraction(weight) * ((ax - bx) ** 2 + (ay - by) ** 2) - ((cx - dx) ** 2 + (cy - dy) ** 2))


def _naive_diametral(a, b, c):
    v = (a[0] - c[0]) * (b[0] - c[0]) + (a[1] - c[1]) * (b[1] - c[1])
    return -_sgn(v)


@settings(max_examples=200)
@given(
    cx=st.floats(-1e6, 1e6),
    cy=st.floats(-1e6, 1e6),
    rad=st.floats(1e-3, 1e3),
    t=st.floats(0, 2 * math.pi),
    u=st.floats(0, 2 * math.pi),
    scale=st.sampled_from([1.0, 1e-200, 1e200]),
)
def test_diametral_is_exact_near_the_circle(cx, cy, rad, t, u, scale):
    # c is computed (with round-off) on the circle with diameter a-b.
    a = (scale * (cx + rad * math.cos(t)), scale * (cy + rad * math.sin(t)))
    b = (scale * (cx - rad * math.cos(t)), scale * (cy - rad * math.sin(t)))
    c = (scale * (cx + rad * math.cos(u)), scale * (cy + rad * math.sin(u)))
    expected = ref_diametral(a, b, c)
    assert int(P.indiametral(a, b, c)) == expected
    assert P.indiametral_scalar(*a, *b, *c) == expected
    assert int(P.indiametral(b, a, c)) == expected  # symmetric in a and b
    assert int(P.indiametral_exact(np.array([a]), np.array([b]), np.array([c]))[0]) == expected


def test_float_evaluation_would_err():
    # a - c rounds away a tiny offset: plain floats say "on the circle" (0), the
    # exact sign is -+1. Shifting y and scaling by powers of two keeps that.
    for delta in (1e-20, -1e-20, 2.0**-60, -(2.0**-70)):
        for shift, scale in ((0.0, 1.0), (4.0, 1.0), (-1024.0, 2.0**-30), (3.0, 2.0**40)):
            a = (delta * scale, shift * scale)
            c = (1.0 * scale, (1.0 + shift) * scale)
            b = (2.0 * scale, shift * scale)
            expected = ref_diametral(a, b, c)
            assert expected == (-1 if delta > 0 else 1)
            assert _naive_diametral(a, b, c) != expected
            assert int(P.indiametral(a, b, c)) == expected
            assert P.indiametral_scalar(*a, *b, *c) == expected


def test_diametral_broadcasts_and_covers_the_float_range():
    rng = np.random.default_rng(4)
    base = rng.integers(-4, 5, size=(60, 3, 2)).astype(np.float64)
    for scale in (1.0, 2.0**-1070, 2.0**1020, 0.1):
        pts = base * scale
        got = P.indiametral(pts[:, 0], pts[:, 1], pts[:, 2])
        assert got.shape == (60,)
        assert got.tolist() == [ref_diametral(*row) for row in pts.tolist()]
        assert [P.indiametral_scalar(*row[0], *row[1], *row[2]) for row in pts.tolist()] == got.tolist()
    grid = P.indiametral(
        [0.0, 0.0],
        np.array([[2.0, 0.0], [0.0, 2.0]])[:, None, :],
        np.array([[1.0, 1.0], [1.0, 0.5], [5.0, 5.0]])[None, :, :],
    )
    assert grid.shape == (2, 3) and grid.tolist() == [[0, 1, -1], [0, -1, -1]]


@settings(max_examples=200)
@given(
    x=st.floats(-1e6, 1e6),
    y=st.floats(-1e6, 1e6),
    t=st.floats(0, 2 * math.pi),
    rad=st.floats(1e-3, 1e3),
    ulps=st.integers(-2, 2),
    weight=st.sampled_from([1, 4]),
    scale=st.sampled_from([1.0, 2.0**-900, 2.0**900]),
)
def test_compare_lengths_is_exact_at_ties(x, y, t, rad, ulps, weight, scale):
    # d is on the circle of radius rad (weight 1) or 2 rad (weight 4) around c, nudged by a few ulps.
    a = (scale * x, scale * y)
    b = (scale * (x + rad * math.cos(t)), scale * (y + rad * math.sin(t)))
    k = math.sqrt(weight)
    dx = x + k * rad * math.sin(t)
    for _ in range(abs(ulps)):
        dx = math.nextafter(dx, math.inf if ulps > 0 else -math.inf)
    d = (scale * dx, scale * (y - k * rad * math.cos(t)))
    expected = ref_lengths(a, b, a, d, weight)
    assert int(P.compare_lengths(a, b, a, d, weight=weight)) == expected
    assert (
        int(P.compare_lengths_exact(np.array([a]), np.array([b]), np.array([a]), np.array([d]), weight)[0]) == expected
    )


def test_compare_lengths_exact_ties_and_weights():
    a, b = (0.0, 0.0), (3.0, 4.0)
    assert int(P.compare_lengths(a, b, a, (5.0, 0.0))) == 0
    assert int(P.compare_lengths(a, (1.5, 2.0), a, (5.0, 0.0), weight=4)) == 0
    assert int(P.compare_lengths(a, (1.5, np.nextafter(2.0, 3.0)), a, (5.0, 0.0), weight=4)) == 1
    assert int(P.compare_lengths(a, (6.0, 8.0), a, (5.0, 0.0), weight=0.25)) == 0
    huge = 1.5e308
    assert int(P.compare_lengths((-huge, 0.0), (huge, 0.0), (0.0, -huge), (0.0, huge))) == 0
    for bad in (3.0, 0.0, -4.0, 2.0**9):
        with pytest.raises(ValueError):
            P.compare_lengths(a, b, a, b, weight=bad)
