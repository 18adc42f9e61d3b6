"""Adversarial tests of the exact predicates, in the style of robust-predicates' suite.

Three implementations of ``orient2d`` and ``incircle`` are compared row by row:

* :func:`delcheck.predicates.orient2d` / :func:`~delcheck.predicates.incircle`:
  the numpy float filter and, for the rows it cannot decide, the exact
  Python-integer path (or, on the compiled engine, for
  ``engine.COMPILED_EXACT_MIN_ROWS`` undecided rows and more, the C extension: so
  every check also runs the integer path on a subsample of at most
  ``integer`` rows);
* :func:`delcheck.predicates.orient2d_batch` / :func:`~delcheck.predicates.incircle_batch`:
  the C extension's filter and Shewchuk's expansion arithmetic on every row
  (when the extension is built);
* :func:`delcheck.predicates.orient2d_scalar` / :func:`~delcheck.predicates.incircle_scalar` (on subsamples);

and against two independent references:

* an *analytic* answer where the construction gives one: a point ``k`` ulps
  off an exactly representable line is on the side of ``k``; a point ``k``
  ulps off an exact Pythagorean circle is inside or outside by the sign of
  ``k`` (and outside both ways along a tangent); scaling by a power of two
  changes no sign; the near-diagonal grids of Kettner et al. have the sign
  of ``j - i``;
* :class:`fractions.Fraction`: every float is a rational, and the textbook
  determinants are evaluated exactly (:func:`frac_orient`,
  :func:`frac_incircle`), on a subsample of the bulk and on every row of the
  small families.

Row counts are recorded in :data:`COUNTS` (``random``, ``adversarial``,
``fraction``, ``analytic``); :func:`test_zz_case_counts` checks the totals
(at least 1e6 random and 1e5 adversarial rows) and writes them to
``$DELCHECK_CASE_COUNTS`` when that is set (docs/robustness.md quotes them).
"""

from __future__ import annotations

import itertools
import json
import math
import os
import zlib
from fractions import Fraction

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

from delcheck import engine
from delcheck import predicates as P

try:
    from delcheck import _core  # noqa: F401 - only whether it is built
except ImportError:  # the numpy engine only: the compiled batches are not compared
    BUILT = False
else:
    BUILT = True

ULP_HALF = 2.0**-53  # the ulp of numbers in [0.5, 1)
COUNTS: dict[str, int] = {"random": 0, "adversarial": 0, "fraction": 0, "analytic": 0, "scalar": 0}
_CONTRIBUTORS: set[str] = set()


@pytest.fixture
def rng(request):
    """A generator seeded by the test's name: the same rows on every run."""
    return np.random.default_rng(zlib.crc32(request.node.name.encode()))


# ---------------------------------------------------------------------------
# the Fraction reference (independent: no delcheck code)


def _sgn(v) -> int:
    return (v > 0) - (v < 0)


def frac_orient(a, b, c) -> np.ndarray:
    out = []
    for (ax, ay), (bx, by), (cx, cy) in zip(np.asarray(a).tolist(), np.asarray(b).tolist(), np.asarray(c).tolist()):
        ax, ay, bx, by, cx, cy = map(Fraction, (ax, ay, bx, by, cx, cy))
        out.append(_sgn((bx - ax) * (cy - ay) - (by - ay) * (cx - ax)))
    return np.array(out, dtype=np.int8)


def frac_incircle(a, b, c, d) -> np.ndarray:
    out = []
    rows = zip(*(np.asarray(p).tolist() for p in (a, b, c, d)))
    for (ax, ay), (bx, by), (cx, cy), (dx, dy) in rows:
        ax, ay, bx, by, cx, cy, dx, dy = map(Fraction, (ax, ay, bx, by, cx, cy, dx, dy))
        adx, ady, bdx, bdy, cdx, cdy = ax - dx, ay - dy, bx - dx, by - dy, cx - dx, cy - dy
        det = (
            (adx * adx + ady * ady) * (bdx * cdy - bdy * cdx)
            - (bdx * bdx + bdy * bdy) * (adx * cdy - ady * cdx)
            + (cdx * cdx + cdy * cdy) * (adx * bdy - ady * bdx)
        )
        out.append(_sgn(det))
    return np.array(out, dtype=np.int8)


# ---------------------------------------------------------------------------
# the comparison


def _rows(*pts):
    arrays = [np.asarray(p, dtype=np.float64) for p in pts]
    shape = np.broadcast_shapes(*(x.shape for x in arrays))
    return [np.ascontiguousarray(np.broadcast_to(x, shape)).reshape(-1, 2) for x in arrays]


INTEGER_ROWS = 20_000  # rows of the integer path's subsample


def _subsample(signs: np.ndarray, k: int | None, rng) -> np.ndarray:
    """All rows (k None), or k rows: up to a third of them exact zeros, the rest uniform."""
    n = len(signs)
    if k is None or k >= n:
        return np.arange(n)
    zeros = np.flatnonzero(signs == 0)
    take_z = rng.choice(zeros, min(len(zeros), k // 3), replace=False) if len(zeros) else zeros
    rest = rng.choice(n, k - len(take_z), replace=False)
    return np.unique(np.concatenate([take_z, rest]))


def _integer_check(fn, pts, got, k, rng):
    """The exact integer path (`fn`, every row) on a subsample of at most k rows agrees with `got`."""
    idx = np.sort(rng.choice(len(got), min(k, len(got)), replace=False))
    sub = fn(*(p[idx] for p in pts))
    bad = np.flatnonzero(sub != got[idx])
    assert len(bad) == 0, f"integer path != kernels at {[p[idx][bad[0]] for p in pts]}: {sub[bad[0]]}"


def check_orient(a, b, c, *, kind, expected=None, fraction=None, rng=None, scalar=200, integer=INTEGER_ROWS):
    """Every implementation agrees (and with `expected`); Fraction on `fraction` rows (all if None)."""
    a, b, c = _rows(a, b, c)
    rng = rng if rng is not None else np.random.default_rng(len(a))
    got = P.orient2d(a, b, c)
    if BUILT:
        kern = P.orient2d_batch(a, b, c)
        bad = np.flatnonzero(got != kern)
        assert len(bad) == 0, (
            f"predicates != kernels at {a[bad[0]]}, {b[bad[0]]}, {c[bad[0]]}: {got[bad[0]]} {kern[bad[0]]}"
        )
    _integer_check(P.orient2d_exact, (a, b, c), got, integer, rng)
    if expected is not None:
        expected = np.broadcast_to(np.asarray(expected, dtype=np.int8), got.shape)
        bad = np.flatnonzero(got != expected)
        assert len(bad) == 0, (
            f"orient2d{tuple(map(tuple, (a[bad[0]], b[bad[0]], c[bad[0]])))} = {got[bad[0]]}, "
            f"expected {expected[bad[0]]}"
        )
        COUNTS["analytic"] += len(got)
    idx = _subsample(got, fraction, rng)
    ref = frac_orient(a[idx], b[idx], c[idx])
    bad = np.flatnonzero(got[idx] != ref)
    assert len(bad) == 0, (
        f"orient2d{tuple(map(tuple, (a[idx][bad[0]], b[idx][bad[0]], c[idx][bad[0]])))} = "
        f"{got[idx][bad[0]]}, Fraction says {ref[bad[0]]}"
    )
    for i in idx[:scalar].tolist():  # with Python floats, as the library calls it
        assert P.orient2d_scalar(*a[i].tolist(), *b[i].tolist(), *c[i].tolist()) == got[i]
    COUNTS[kind] += len(got)
    COUNTS["fraction"] += len(idx)
    COUNTS["scalar"] += min(scalar, len(idx))
    return got


def check_incircle(a, b, c, d, *, kind, expected=None, fraction=None, rng=None, scalar=200, integer=INTEGER_ROWS):
    a, b, c, d = _rows(a, b, c, d)
    rng = rng if rng is not None else np.random.default_rng(len(a))
    got = P.incircle(a, b, c, d)
    if BUILT:
        kern = P.incircle_batch(a, b, c, d)
        bad = np.flatnonzero(got != kern)
        assert len(bad) == 0, (
            f"predicates != kernels at {a[bad[0]]}, {b[bad[0]]}, {c[bad[0]]}, {d[bad[0]]}: {got[bad[0]]} {kern[bad[0]]}"
        )
    _integer_check(P.incircle_exact, (a, b, c, d), got, integer, rng)
    if expected is not None:
        expected = np.broadcast_to(np.asarray(expected, dtype=np.int8), got.shape)
        bad = np.flatnonzero(got != expected)
        assert len(bad) == 0, (
            f"incircle{tuple(map(tuple, (a[bad[0]], b[bad[0]], c[bad[0]], d[bad[0]])))} = "
            f"{got[bad[0]]}, expected {expected[bad[0]]}"
        )
        COUNTS["analytic"] += len(got)
    idx = _subsample(got, fraction, rng)
    ref = frac_incircle(a[idx], b[idx], c[idx], d[idx])
    bad = np.flatnonzero(got[idx] != ref)
    assert len(bad) == 0, (
        f"incircle{tuple(map(tuple, (a[idx][bad[0]], b[idx][bad[0]], c[idx][bad[0]], d[idx][bad[0]])))}"
        f" = {got[idx][bad[0]]}, Fraction says {ref[bad[0]]}"
    )
    for i in idx[:scalar].tolist():  # with Python floats, as repair's Python kernels call it
        assert P.incircle_scalar(*a[i].tolist(), *b[i].tolist(), *c[i].tolist(), *d[i].tolist()) == got[i]
    COUNTS[kind] += len(got)
    COUNTS["fraction"] += len(idx)
    COUNTS["scalar"] += min(scalar, len(idx))
    return got


def _contributes(name):
    _CONTRIBUTORS.add(name)


def nudge(x: np.ndarray, steps) -> np.ndarray:
    """Move every entry of ``x`` by ``steps`` ulps (signed, elementwise)."""
    x = np.array(x, dtype=np.float64)
    steps = np.broadcast_to(np.asarray(steps), x.shape)
    for k in range(int(np.abs(steps).max(initial=0))):
        up, down = steps > k, -steps > k
        x[up] = np.nextafter(x[up], np.inf)
        x[down] = np.nextafter(x[down], -np.inf)
    return x


def lattice_circle(r: int) -> np.ndarray:
    """Every integer point of the circle x**2 + y**2 = r**2, as int64 (m, 2)."""
    pts = []
    for x in range(-r, r + 1):
        y2 = r * r - x * x
        y = math.isqrt(y2)
        if y * y == y2:
            pts += [(x, y)] + ([(x, -y)] if y else [])
    return np.array(pts, dtype=np.int64)


# ---------------------------------------------------------------------------
# 1e6 random rows of each predicate, in eight families


def _random_family(name: str, rng, n: int):
    """n rows of four points of one random family."""
    if name == "uniform":
        return [rng.uniform(-1, 1, (n, 2)) for _ in range(4)]
    if name == "row_power_of_two":  # one exact scale per row, anywhere in the range
        s = 2.0 ** rng.integers(-1000, 990, (n, 1))
        return [rng.uniform(-1, 1, (n, 2)) * s for _ in range(4)]
    if name == "small_integers":  # many exact degeneracies: the exact path
        scale = np.where(rng.random((n, 1)) < 0.5, 1.0, 0.1)
        return [rng.integers(-3, 4, (n, 2)) * scale for _ in range(4)]
    if name == "dyadic_grid":  # a small grid of step 2**-30 at an offset: cancellation, and exact degeneracies
        return [0.75 + rng.integers(-16, 17, (n, 2)) * 2.0**-30 for _ in range(4)]
    if name == "near_collinear":  # c = a + t (b - a) rounded, d random near the segment
        a, b = rng.uniform(-1, 1, (n, 2)), rng.uniform(-1, 1, (n, 2))
        t = rng.uniform(-2, 3, (n, 2))[:, :1]
        c = a + t * (b - a)
        return [a, b, c, c + rng.uniform(-1e-12, 1e-12, (n, 2))]
    if name == "near_cocircular":  # cos/sin points of one circle per row
        centre = rng.uniform(-10, 10, (n, 1, 2))
        radius = 10.0 ** rng.uniform(-3, 3, (n, 1, 1))
        theta = rng.uniform(0, 2 * np.pi, (n, 4, 1))
        pts = centre + radius * np.concatenate([np.cos(theta), np.sin(theta)], axis=2)
        return [pts[:, k] for k in range(4)]
    if name == "wide_exponents":  # per coordinate, 2**-200..2**200 around a per-row exponent anywhere in the range
        row = rng.integers(-800, 780, (n, 1))
        return [rng.uniform(-1, 1, (n, 2)) * 2.0 ** (row + rng.integers(-200, 200, (n, 2))) for _ in range(4)]
    if name == "special_values":
        special = np.array(
            [
                0.0,
                -0.0,
                5e-324,
                -5e-324,
                2.0**-1022,
                1.7976931348623157e308,
                -1.7976931348623157e308,
                2.0**-1074 * 3,
                1.0,
                -1.0,
                0.5,
                0.1,
                1e-300,
                1e300,
                2.0**52,
                2.0**53 + 2,
            ]
        )
        return [
            np.where(rng.random((n, 2)) < 0.7, rng.choice(special, (n, 2)), rng.uniform(-1, 1, (n, 2)))
            for _ in range(4)
        ]
    raise ValueError(name)


# Rows per family: 1e6 in all, fewer where every row is undecided and huge integers are slow.
RANDOM_FAMILIES = {
    "uniform": 260_000,
    "row_power_of_two": 125_000,
    "small_integers": 125_000,
    "dyadic_grid": 125_000,
    "near_collinear": 125_000,
    "near_cocircular": 125_000,
    "wide_exponents": 100_000,
    "special_values": 15_000,
}


@pytest.mark.parametrize("family", sorted(RANDOM_FAMILIES))
def test_random_rows(family, rng):
    """25k to 250k rows per family and predicate (1e6 each in all), Fraction on 1500 of them.

    Also the permutation rules: orient2d is invariant under rotation of its
    arguments and flips under a swap; incircle likewise for even and odd
    permutations.
    """
    _contributes(f"random:{family}")
    n = RANDOM_FAMILIES[family]
    a, b, c, d = _random_family(family, rng, n)
    slow = family in ("wide_exponents", "special_values")  # huge Python integers: a smaller integer sample
    o = check_orient(a, b, c, kind="random", fraction=1500, rng=rng, integer=4000 if slow else 20_000)
    i = check_incircle(a, b, c, d, kind="random", fraction=1500, rng=rng, integer=2000 if slow else 20_000)
    m = 4000 if slow else 20_000  # symmetries on a slice
    np.testing.assert_array_equal(P.orient2d(b[:m], c[:m], a[:m]), o[:m])
    np.testing.assert_array_equal(P.orient2d(b[:m], a[:m], c[:m]), -o[:m])
    np.testing.assert_array_equal(P.incircle(b[:m], c[:m], a[:m], d[:m]), i[:m])
    np.testing.assert_array_equal(P.incircle(b[:m], a[:m], c[:m], d[:m]), -i[:m])
    np.testing.assert_array_equal(P.incircle(a[:m], b[:m], d[:m], c[:m]), -i[:m])
    if family in ("small_integers", "dyadic_grid", "special_values"):
        assert (o == 0).any() and (i == 0).any()


# ---------------------------------------------------------------------------
# Kettner et al.'s near-diagonal grids ("Classroom examples of robustness
# problems in geometric computations") and robust-predicates' 128 x 128 one


def _diagonal_grid(x0: float, step: float, size: int):
    i, j = np.meshgrid(np.arange(size), np.arange(size), indexing="ij")
    i, j = i.ravel(), j.ravel()
    return np.column_stack([x0 + i * step, x0 + j * step]), i, j


@pytest.mark.parametrize("q, r", [(12.0, 24.0), (24.0, 12.0), (18.0, 16.8), (-7.25, 1e6)])
def test_near_diagonal_grid_against_the_line_y_equals_x(q, r, rng):
    """p = (0.5 + i ulp, 0.5 + j ulp) against the line through (q, q) and (r, r).

    orient2d(p, (q, q), (r, r)) = (q - r)(px - py) exactly, so its sign is
    sign(q - r) * sign(i - j): zero on the diagonal, and it flips exactly
    there. Every permutation of the three points is checked against the
    permutation's parity. (12, 24) is Kettner et al.'s Figure 1 and
    (18, 16.8) robust-predicates' (there around 0.95, step 2**-50).
    """
    _contributes(f"diag:{q}:{r}")
    for x0, step, size in ((0.5, ULP_HALF, 256), (0.95, 2.0**-50, 128)):
        p, i, j = _diagonal_grid(x0, step, size)
        assert np.all(p[:, 0] - x0 == i * step)  # the grid is exact
        base = (np.sign(q - r) * np.sign(i - j)).astype(np.int8)
        pts = [p, np.array([q, q]), np.array([r, r])]
        for perm in itertools.permutations(range(3)):
            parity = 1 if perm in ((0, 1, 2), (1, 2, 0), (2, 0, 1)) else -1
            check_orient(*(pts[k] for k in perm), kind="adversarial", expected=parity * base, fraction=300, rng=rng)


@pytest.mark.parametrize(
    "p0, q, r",
    [
        (
            (0.50000000000002531, 0.5000000000000171),
            (17.300000000000001, 17.300000000000001),
            (24.00000000000005, 24.0000000000000053),
        ),  # Kettner et al., Figure 2
        ((0.5, 0.5), (8.8000000000000007, 7.7000000000000002), (12.1, 12.1)),  # Figure 3
        (
            (7.3000000000000194, 7.3000000000000167),
            (24.000000000000068, 24.000000000000071),
            (24.00000000000005, 24.000000000000053),
        ),  # the hull failure's points
    ],
)
def test_kettner_classroom_grids(p0, q, r, rng):
    """256 x 256 ulp grids at p0 (as published) and centred where the line qr crosses x = p0.x,
    against q and r: Fraction on 2048 rows of each, the others by agreement."""
    _contributes(f"kettner:{p0}")
    x0 = p0[0]
    on_line = q[1] + (x0 - q[0]) * (r[1] - q[1]) / (r[0] - q[0])  # rounded: near the line
    ux, uy = math.ulp(x0), math.ulp(on_line)
    i, j = np.meshgrid(np.arange(256), np.arange(256), indexing="ij")
    i, j = i.ravel(), j.ravel()
    for corner, centred in ((p0, False), ((x0 - 128 * ux, on_line - 128 * uy), True)):
        p = np.column_stack([corner[0] + i * math.ulp(corner[0]), corner[1] + j * math.ulp(corner[1])])
        got = check_orient(p, np.array(q), np.array(r), kind="adversarial", fraction=2048, rng=rng)
        if centred:
            assert (got == 1).any() and (got == -1).any()
            naive = np.sign((q[0] - p[:, 0]) * (r[1] - p[:, 1]) - (q[1] - p[:, 1]) * (r[0] - p[:, 0]))
            assert (naive != got).any()  # plain floats get these wrong: the grids are hard


# ---------------------------------------------------------------------------
# exact lines, and points nudged off them by 1..3 ulps


def _exact_lines(rng, n: int, scaled: bool = True):
    """a, b with 40-bit dyadic coordinates and c = a + t (b - a), t = m / 16: c exact, on the line.

    With ``scaled`` every row is then multiplied by a random power of two in [2**-1040, 2**980)."""
    a = rng.integers(-(2**20), 2**20, (n, 2)) * 2.0**-20
    b = rng.integers(-(2**20), 2**20, (n, 2)) * 2.0**-20
    vertical = rng.random(n) < 0.05  # some vertical and horizontal lines
    b[vertical, 0] = a[vertical, 0]
    horizontal = rng.random(n) < 0.05
    b[horizontal, 1] = a[horizontal, 1]
    t = rng.integers(-64, 65, (n, 1)) / 16.0
    c = a + t * (b - a)
    if not scaled:
        return a, b, c
    s = 2.0 ** rng.integers(-1040, 980, (n, 1))  # an exact scaling: anywhere in the range
    return a * s, b * s, c * s


def test_points_nudged_off_exact_lines(rng):
    """orient2d(a, b, c') for c' = c moved by k ulps in y (x): exactly sign(k) * sign(bx - ax)
    (-sign(k) * sign(by - ay)); zero when the move is along the line. The sign flips exactly at the line."""
    _contributes("lines")
    n = 10_000
    a, b, c = _exact_lines(rng, n)
    assert np.all(np.isfinite(c))
    check_orient(a, b, c, kind="adversarial", expected=0, fraction=500, rng=rng)
    sx, sy = np.sign(b[:, 0] - a[:, 0]).astype(np.int8), np.sign(b[:, 1] - a[:, 1]).astype(np.int8)
    results = {}
    for k in (-3, -2, -1, 1, 2, 3):
        cy = np.column_stack([c[:, 0], nudge(c[:, 1], k)])
        results["y", k] = check_orient(a, b, cy, kind="adversarial", expected=np.sign(k) * sx, fraction=300, rng=rng)
        cx = np.column_stack([nudge(c[:, 0], k), c[:, 1]])
        results["x", k] = check_orient(a, b, cx, kind="adversarial", expected=-np.sign(k) * sy, fraction=300, rng=rng)
        # c nudged, and the line given in the other direction and from c's side
        check_orient(b, a, cy, kind="adversarial", expected=-np.sign(k) * sx, fraction=0, rng=rng)
        check_orient(cy, a, b, kind="adversarial", expected=np.sign(k) * sx, fraction=0, rng=rng)
    for axis in "xy":
        assert np.array_equal(results[axis, 1], -results[axis, -1])


# ---------------------------------------------------------------------------
# exact Pythagorean circles, and points nudged off them


@pytest.mark.parametrize("radius", [5, 25, 65, 325, 1105, 5525])
def test_points_nudged_off_exact_circles(radius, rng):
    """Four integer points of x**2 + y**2 = R**2, translated by a dyadic centre and scaled by 2**s
    (exactly cocircular: 0). d moved by k ulps in x: inside or outside by sign(k) * sign(dx - cx),
    and outside both ways where the move is tangent (dx == cx); the sign flips exactly at the circle.
    The expected signs are computed in int64 from the lattice points alone."""
    _contributes(f"circle:{radius}")
    ring = lattice_circle(radius)
    n = 2000
    idx = np.array([rng.choice(len(ring), 4, replace=False) for _ in range(n)])
    top = np.flatnonzero(ring[:, 0] == 0)  # force tangent moves on some rows
    idx[: n // 10, 3] = top[0]
    idx[: n // 10, :3] = [
        [k for k in rng.choice(len(ring), 4, replace=False) if k != top[0]][:3] for _ in range(n // 10)
    ]
    L = [ring[idx[:, k]] for k in range(4)]  # int64 lattice points
    centre = rng.integers(-1024, 1025, (n, 2)) / 8.0
    s = 2.0 ** rng.integers(-600, 600, (n, 1))
    pts = [(q + centre) * s for q in L]
    a, b, c, d = pts
    # orientation of (a, b, c) from the integers: never 0 for three points of a circle
    o = np.sign(
        (L[1][:, 0] - L[0][:, 0]) * (L[2][:, 1] - L[0][:, 1]) - (L[1][:, 1] - L[0][:, 1]) * (L[2][:, 0] - L[0][:, 0])
    ).astype(np.int8)
    assert np.all(o != 0)
    check_incircle(a, b, c, d, kind="adversarial", expected=0, fraction=200, rng=rng)
    u = np.sign(L[3][:, 0])  # sign of dx - cx
    got = {}
    for k in (-3, -2, -1, 1, 2, 3):
        dn = np.column_stack([nudge(d[:, 0], k), d[:, 1]])
        outside = np.where(u == 0, 1, u * np.sign(k))  # |d' - centre|**2 - R**2 = 2 (dx - cx) delta + delta**2
        got[k] = check_incircle(a, b, c, dn, kind="adversarial", expected=-outside * o, fraction=150, rng=rng)
        dn = np.column_stack([d[:, 0], nudge(d[:, 1], k)])
        outside = np.where(L[3][:, 1] == 0, 1, np.sign(L[3][:, 1]) * np.sign(k))
        check_incircle(a, b, c, dn, kind="adversarial", expected=-outside * o, fraction=150, rng=rng)
    flips = u != 0
    assert np.array_equal(got[1][flips], -got[-1][flips]) and np.all(got[1][~flips] == got[-1][~flips])
    # a corner of the triangle moved instead: only Fraction knows
    an = np.column_stack([nudge(a[:, 0], rng.integers(-2, 3, n)), a[:, 1]])
    check_incircle(an, b, c, d, kind="adversarial", fraction=300, rng=rng)


def test_robust_predicates_incircle_fixtures():
    """robust-predicates' incircle cases, in delcheck's sign convention."""
    _contributes("rp_incircle")
    a, b, c = np.array([1.0, 0.0]), np.array([-1.0, 0.0]), np.array([0.0, 1.0])  # clockwise
    assert P.orient2d(a, b, c) == -1
    near_inside, near_outside = np.nextafter(-1.0, 0.0), np.nextafter(-1.0, -2.0)
    check_incircle(
        a,
        b,
        c,
        [[0.0, near_inside], [0.0, near_outside], [0.0, -1.0], [-0.5, 0.0], [-1.5, 0.0]],
        kind="adversarial",
        expected=[-1, 1, 0, -1, 1],
    )
    # (0, x), (-x, -x), (x, -x) is counter-clockwise; its circle has centre (0, -x/4), radius 5x/4.
    x = 10.0 ** np.arange(-300, 301, dtype=np.float64)[:, None]
    mant, expo = np.frexp(x)
    x = np.ldexp(np.round(mant * 2.0**40), expo - 40)  # 40 significant bits: 2x and 1.5x are exact
    z = np.zeros_like(x)
    a, b, c = np.hstack([z, x]), np.hstack([-x, -x]), np.hstack([x, -x])
    check_incircle(a, b, c, np.hstack([z, z]), kind="adversarial", expected=1)
    check_incircle(a, b, c, np.hstack([z, 2 * x]), kind="adversarial", expected=-1)
    check_incircle(a, b, c, np.hstack([z, x]), kind="adversarial", expected=0)
    check_incircle(a, b, c, np.hstack([z, -1.5 * x]), kind="adversarial", expected=0)  # (0, -3x/2) is on it
    check_incircle(a, b, c, np.hstack([z, nudge(-1.5 * x[:, 0], 1)[:, None]]), kind="adversarial", expected=1)
    check_incircle(a, b, c, np.hstack([z, nudge(-1.5 * x[:, 0], -1)[:, None]]), kind="adversarial", expected=-1)
    # orient2d: robust-predicates' three signs, and a point one ulp of 2 above the diagonal
    check_orient(
        [[0.0, 0.0]] * 4,
        [[1.0, 1.0], [0.0, 1.0], [0.5, 0.5], [1.0, 1.0]],
        [[0.0, 1.0], [1.0, 1.0], [1.0, 1.0], [2.0, 2.0 + 2.0**-51]],
        kind="adversarial",
        expected=[1, -1, 0, 1],
    )


# ---------------------------------------------------------------------------
# scale sweeps


def _sweep_base(rng):
    """1000 rows: cocircular, nudged, grid rectangles, exact and nudged lines, random, Kettner."""
    ring = lattice_circle(65)
    m = 160
    idx = np.array([rng.choice(len(ring), 4, replace=False) for _ in range(m)])
    circ = [ring[idx[:, k]].astype(float) for k in range(4)]
    nud = [p.copy() for p in circ]
    nud[3] = np.column_stack([nudge(nud[3][:, 0], rng.choice([-2, -1, 1, 2], m)), nud[3][:, 1]])
    i0, j0 = rng.integers(0, 100, (2, m))
    i1, j1 = i0 + rng.integers(1, 9, m), j0 + rng.integers(1, 9, m)
    grid = [np.column_stack(v) / 10.0 for v in ((i0, j0), (i1, j0), (i1, j1), (i0, j1))]
    la, lb, lc = _exact_lines(rng, m, scaled=False)
    line = [la, lb, lc, nudge(lc, rng.choice([-1, 1], (m, 2)))]
    rand = [rng.uniform(-1, 1, (m, 2)) for _ in range(4)]
    p, _, _ = _diagonal_grid(0.5, ULP_HALF, 13)
    kett = [p[:m], np.tile([12.0, 12.0], (m, 1)), np.tile([24.0, 24.0], (m, 1)), p[::-1][:m]]
    return [np.vstack(parts) for parts in zip(circ, nud, grid, line, rand, kett)]


def test_power_of_two_scale_sweep_keeps_every_sign(rng):
    """Every row scaled by 2**k, k = -1000, -984, ..., 1000 (and 1000): where the scaling is exact (no bit lost
    to underflow, nothing overflows) no sign changes. The rows it is inexact for are compared with
    Fraction."""
    _contributes("sweep2")
    base = _sweep_base(rng)
    o0 = check_orient(*base[:3], kind="adversarial")
    i0 = check_incircle(*base, kind="adversarial")
    assert (o0 == 0).sum() > 100 and (i0 == 0).sum() > 200
    exact_rows = 0
    scales = list(range(-1000, 1001, 16)) + [1000]
    for k in scales:
        f = 2.0**k
        with np.errstate(over="ignore", under="ignore"):
            pts = [q * f for q in base]
            exact = np.all([np.all(np.isfinite(q) & (q / f == p), axis=1) for p, q in zip(base, pts)], axis=0)
        check_orient(*(q[exact] for q in pts[:3]), kind="adversarial", expected=o0[exact], fraction=0)
        check_incircle(*(q[exact] for q in pts), kind="adversarial", expected=i0[exact], fraction=0)
        exact_rows += int(exact.sum())
        inexact = np.flatnonzero(~exact & np.all([np.isfinite(q).all(axis=1) for q in pts], axis=0))[:20]
        if len(inexact):
            check_orient(*(q[inexact] for q in pts[:3]), kind="adversarial")
            check_incircle(*(q[inexact] for q in pts), kind="adversarial")
    assert exact_rows > 0.9 * len(scales) * len(base)


def test_power_of_ten_scale_sweep_against_fraction(rng):
    """Rows scaled by 10**k, k = -300, -290, ..., 300 (inexact: the points move), against Fraction."""
    _contributes("sweep10")
    base = [p[::4] for p in _sweep_base(rng)]
    for k in range(-300, 301, 10):
        pts = [q * 10.0**k for q in base]
        keep = np.all([np.isfinite(q).all(axis=1) for q in pts], axis=0)
        pts = [q[keep] for q in pts]
        check_orient(*pts[:3], kind="adversarial", scalar=20)
        check_incircle(*pts, kind="adversarial")


# ---------------------------------------------------------------------------
# near-degenerate families with large offsets, and translations


@pytest.mark.parametrize("offset", [0.0, 1.0, 1e8, 2.0**52, 1e15, -1e300])
def test_near_collinear_and_near_cocircular_far_from_the_origin(offset, rng):
    """Configurations that are degenerate but for rounding, placed at a large offset (cancellation in
    the differences): rounded lines and cos/sin circles, with Fraction on a sample."""
    _contributes(f"offset:{offset}")
    n = 20_000
    scale = max(abs(offset), 1.0)
    a = offset + rng.uniform(-1, 1, (n, 2)) * scale * 1e-6
    u = rng.uniform(-1, 1, (n, 2)) * scale * 1e-6
    t = rng.uniform(-3, 3, (n, 3))
    b, c = a + t[:, :1] * u, a + t[:, 1:2] * u  # rounded: nearly collinear
    check_orient(a, b, c, kind="adversarial", fraction=1000, rng=rng)
    theta = rng.uniform(0, 2 * np.pi, (n, 4))
    r = scale * 1e-6 * rng.uniform(0.5, 2, (n, 1))
    pts = [
        np.column_stack([offset + r[:, 0] * np.cos(theta[:, k]), offset + r[:, 0] * np.sin(theta[:, k])])
        for k in range(4)
    ]
    check_incircle(*pts, kind="adversarial", fraction=800, rng=rng)


def test_exact_translations_keep_signs(rng):
    """Adding a dyadic offset that keeps every coordinate exact changes no sign."""
    _contributes("translate")
    base = _sweep_base(rng)
    o0, i0 = P.orient2d(*base[:3]), P.incircle(*base)
    for offset in (1.0, 1024.0, -(2.0**20), 2.0**30):
        pts = [q + offset for q in base]
        exact = np.all([np.all(q - offset == p, axis=1) for p, q in zip(base, pts)], axis=0)
        assert exact.mean() > 0.15
        check_orient(*(q[exact] for q in pts[:3]), kind="adversarial", expected=o0[exact], fraction=100, rng=rng)
        check_incircle(*(q[exact] for q in pts), kind="adversarial", expected=i0[exact], fraction=100, rng=rng)


# ---------------------------------------------------------------------------
# the compiled dispatch and the array interface


def test_compiled_dispatch_of_many_undecided_rows(monkeypatch, rng):
    """Many undecided rows go to the kernels, few to Python integers: the same signs either way."""
    _contributes("dispatch")
    base = _sweep_base(rng)
    reps = 12  # 12k rows, most of them undecided by the filter
    pts = [np.tile(q, (reps, 1)) * 2.0 ** np.repeat(rng.integers(-900, 900, reps), len(q))[:, None] for q in base]
    ref_o, ref_i = P.orient2d_exact(*pts[:3]), P.incircle_exact(*pts)
    for threshold in (1000, 1 << 62):
        monkeypatch.setattr(engine, "COMPILED_EXACT_MIN_ROWS", threshold)
        np.testing.assert_array_equal(P.orient2d(*pts[:3]), ref_o)
        np.testing.assert_array_equal(P.incircle(*pts), ref_i)
        assert P.filter_stats["incircle_exact"] >= 1000
    COUNTS["adversarial"] += 2 * len(pts[0])


def test_broadcasting_equals_rows(rng):
    a = rng.uniform(-1, 1, (7, 1, 2))
    b = np.array([0.25, 0.5])
    c = rng.integers(-2, 3, (1, 5, 2)) / 4.0
    d = rng.uniform(-1, 1, (7, 5, 2))
    got = P.incircle(a, b, c, d)
    assert got.shape == (7, 5)
    flat = [np.broadcast_to(p, (7, 5, 2)).reshape(-1, 2) for p in (a, b, c, d)]
    np.testing.assert_array_equal(got.reshape(-1), frac_incircle(*flat))
    np.testing.assert_array_equal(P.orient2d(a, b, c).reshape(-1), frac_orient(*flat[:3]))


# ---------------------------------------------------------------------------
# hypothesis: any finite floats, and exact configurations nudged


_finite = st.one_of(
    st.floats(allow_nan=False, allow_infinity=False),
    st.floats(-4, 4, allow_nan=False, width=16).map(float),
    st.sampled_from([0.0, -0.0, 5e-324, 2.0**-1022, 1.7976931348623157e308, 0.1, 0.3, 0.5, 1e-300, 1e300]),
)


@given(hnp.arrays(np.float64, st.tuples(st.integers(1, 30), st.just(8)), elements=_finite))
def test_property_any_finite_floats_against_fraction(coords):
    check_orient(coords[:, 0:2], coords[:, 2:4], coords[:, 4:6], kind="adversarial", scalar=30)
    check_incircle(coords[:, 0:2], coords[:, 2:4], coords[:, 4:6], coords[:, 6:8], kind="adversarial")


@given(
    st.lists(st.tuples(st.integers(-(2**20), 2**20), st.integers(-(2**20), 2**20)), min_size=2, max_size=2),
    st.integers(-64, 64),
    st.integers(-1040, 980),
    st.integers(-4, 4),
    st.booleans(),
)
def test_property_exact_line_nudged(ab, m, s, k, along_x):
    (ax, ay), (bx, by) = ab
    a = np.array([ax, ay]) * 2.0**-20 * 2.0**s
    b = np.array([bx, by]) * 2.0**-20 * 2.0**s
    c = (np.array([ax, ay]) + m / 16.0 * (np.array([bx, by]) - np.array([ax, ay]))) * 2.0**-20 * 2.0**s
    if along_x:
        c[0] = nudge(c[:1], k)[0]
        expected = -np.sign(k) * np.sign(by - ay)
    else:
        c[1] = nudge(c[1:], k)[0]
        expected = np.sign(k) * np.sign(bx - ax)
    check_orient(a[None], b[None], c[None], kind="adversarial", expected=[expected])


@given(st.sampled_from([5, 25, 65, 325]), st.data())
def test_property_exact_circle_nudged(radius, data):
    ring = [tuple(q) for q in lattice_circle(radius).tolist()]
    pts = data.draw(st.lists(st.sampled_from(ring), min_size=4, max_size=4, unique=True))
    cx, cy = data.draw(st.integers(-512, 512)) / 8.0, data.draw(st.integers(-512, 512)) / 8.0
    s = 2.0 ** data.draw(st.integers(-600, 600))
    k = data.draw(st.integers(-3, 3))
    a, b, c, d = (np.array([[(x + cx) * s, (y + cy) * s]]) for x, y in pts)
    d[0, 0] = nudge(d[0, :1], k)[0]
    (x1, y1), (x2, y2), (x3, y3), (x4, _) = pts
    o = _sgn((x2 - x1) * (y3 - y1) - (y2 - y1) * (x3 - x1))
    outside = 0 if k == 0 else (1 if x4 == 0 else _sgn(x4) * _sgn(k))
    check_incircle(a, b, c, d, kind="adversarial", expected=[-outside * o])


# ---------------------------------------------------------------------------
# the totals


def test_filter_error_bound_is_needed():
    """Rows whose naive sign is wrong by more than half the error bound: a looser filter fails them."""
    import hard_rows
    import oracle

    for a, b, c in hard_rows.ORIENT_ROWS:
        det, bound = hard_rows.naive_orient(a, b, c)
        truth = oracle.orient(a, b, c)
        assert bound / 2 < abs(det) <= bound and (det > 0) - (det < 0) != truth  # the hard kind
        assert P.orient2d(np.array(a), np.array(b), np.array(c)) == truth
        assert P.orient2d_scalar(*a, *b, *c) == truth


def test_zz_case_counts():
    """At least 1e6 random and 1e5 adversarial rows were compared (when the whole module ran)."""
    target = os.environ.get("DELCHECK_CASE_COUNTS")
    if target:
        with open(target, "w") as f:
            json.dump(COUNTS, f, indent=1)
    if not {f"random:{f}" for f in RANDOM_FAMILIES} <= _CONTRIBUTORS:
        pytest.skip("only part of the module ran")
    assert COUNTS["random"] >= 2 * 1_000_000  # 1e6 rows of each predicate
    assert COUNTS["adversarial"] >= 100_000
