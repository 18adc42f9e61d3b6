"""The C extension's predicates agree with the Python-integer reference and the Fraction oracle everywhere.

Every test compares :mod:`delcheck._core` (its raw kernels, and the batch
wrappers :func:`delcheck.predicates.orient2d_batch` /
:func:`~delcheck.predicates.incircle_batch`) with
:func:`delcheck.predicates.orient2d_exact` / :func:`~delcheck.predicates.incircle_exact`
(exact integer arithmetic): the raw kernels wherever they decide, the batch
wrappers on every row. It also checks when the kernels may answer UNDECIDED:
never when the non-zero coordinates of a call are within a factor 2**983
(orient2d) / 2**464 (incircle) of each other.
"""

from __future__ import annotations

import itertools

import numpy as np
import oracle
import pytest
from hypothesis import given
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

from delcheck import predicates as P

C = pytest.importorskip("delcheck._core")


class K:
    """The extension under the names its tests use."""

    UNDECIDED = C.UNDECIDED
    orient2d_raw = staticmethod(C.orient2d)
    incircle_raw = staticmethod(C.incircle)
    orient2d_batch = staticmethod(P.orient2d_batch)
    incircle_batch = staticmethod(P.incircle_batch)


EPS = 2.0**-53
ORIENT_RATIO = 2.0**983
INCIRCLE_RATIO = 2.0**464


# ---------------------------------------------------------------------------
# helpers


def _rows(*pts):
    return [np.ascontiguousarray(p, dtype=np.float64) for p in pts]


def _raw_orient(a, b, c):
    out = np.empty(len(a), dtype=np.int8)
    C.orient2d_rows(*_rows(a, b, c), out)
    return out


def _raw_incircle(a, b, c, d):
    out = np.empty(len(a), dtype=np.int8)
    C.incircle_rows(*_rows(a, b, c, d), out)
    return out


def _exact_stage_incircle(a, b, c, d, out):
    """The expansion-arithmetic stage alone, bypassing the float filter."""
    C.incircle_rows(*_rows(a, b, c, d), out, 1)


def _exact_stage_orient(a, b, c, out):
    C.orient2d_rows(*_rows(a, b, c), out, 1)


def _ratio_ok(pts, limit):
    """Rows whose non-zero |coordinates| are within a factor ``limit``."""
    coords = np.abs(np.hstack(pts))
    nz = coords != 0
    hi = np.where(nz, coords, 0.0).max(axis=1)
    lo = np.where(nz, coords, np.inf).min(axis=1)
    with np.errstate(over="ignore"):
        return ~nz.any(axis=1) | (hi <= lo * limit)


def check_orient(a, b, c):
    """Compare with the reference; return (reference, number of UNDECIDED rows)."""
    a, b, c = (np.ascontiguousarray(p, dtype=np.float64) for p in (a, b, c))
    ref = P.orient2d_exact(a, b, c)
    raw = _raw_orient(a, b, c)
    undecided = raw == K.UNDECIDED
    bad = np.flatnonzero(~undecided & (raw != ref))
    assert len(bad) == 0, f"orient2d row {bad[0]}: {a[bad[0]]} {b[bad[0]]} {c[bad[0]]}: {raw[bad[0]]} != {ref[bad[0]]}"
    assert not (undecided & _ratio_ok([a, b, c], ORIENT_RATIO)).any()
    np.testing.assert_array_equal(K.orient2d_batch(a, b, c), ref)
    return ref, int(undecided.sum())


def check_incircle(a, b, c, d):
    """Compare with the reference; return (reference, number of UNDECIDED rows)."""
    a, b, c, d = (np.ascontiguousarray(p, dtype=np.float64) for p in (a, b, c, d))
    ref = P.incircle_exact(a, b, c, d)
    raw = _raw_incircle(a, b, c, d)
    undecided = raw == K.UNDECIDED
    bad = np.flatnonzero(~undecided & (raw != ref))
    assert len(bad) == 0, (
        f"incircle row {bad[0]}: {a[bad[0]]} {b[bad[0]]} {c[bad[0]]} {d[bad[0]]}: {raw[bad[0]]} != {ref[bad[0]]}"
    )
    assert not (undecided & _ratio_ok([a, b, c, d], INCIRCLE_RATIO)).any()
    np.testing.assert_array_equal(K.incircle_batch(a, b, c, d), ref)
    return ref, int(undecided.sum())


def _nudge(x, steps):
    """Move every entry of ``x`` by ``steps`` ulps (signed, elementwise)."""
    x = x.copy()
    steps = np.broadcast_to(steps, x.shape)
    for k in range(int(np.abs(steps).max(initial=0))):
        up = steps > k
        down = -steps > k
        x[up] = np.nextafter(x[up], np.inf)
        x[down] = np.nextafter(x[down], -np.inf)
    return x


def _lattice_circle(r):
    """Integer points on the circle of radius ``r`` about the origin."""
    return np.array([(x, y) for x in range(-r, r + 1) for y in range(-r, r + 1) if x * x + y * y == r * r], float)


@pytest.fixture(scope="module")
def rng():
    return np.random.default_rng(20240611)


# ---------------------------------------------------------------------------
# constants and the documented examples


def test_filter_constants_are_predicates_constants():
    """The float filter's bounds have one home, predicates.py: the C copies are the same doubles."""
    assert C.CCW_ERRBOUND_A == P._CCW_ERRBOUND_A
    assert C.ICC_ERRBOUND_A == P._ICC_ERRBOUND_A
    assert (C.ORIENT_LO, C.ORIENT_HI) == P._ORIENT_RANGE
    assert (C.INCIRCLE_LO, C.INCIRCLE_HI) == P._INCIRCLE_RANGE
    assert C.CCW_ERRBOUND_A == (3.0 + 16.0 * EPS) * EPS  # Shewchuk's ccwerrboundA
    assert C.ICC_ERRBOUND_A == (10.0 + 96.0 * EPS) * EPS  # iccerrboundA
    assert (C.PLAIN_LO, C.PLAIN_HI) == (2.0**-197, 2.0**248)
    assert C.ORIENT_QUICK_LO == 2.0 ** (C.ORIENT_TMIN + 52) and C.ORIENT_QUICK_HI == 2.0**C.ORIENT_EMAX
    assert C.INCIRCLE_QUICK_LO == 2.0 ** (C.INCIRCLE_TMIN + 52) and C.INCIRCLE_QUICK_HI == 2.0**C.INCIRCLE_EMAX


def test_scalar_kernels_from_python(rng):
    pts = rng.integers(-2, 3, (300, 8)) / 10.0
    ref_o = P.orient2d_exact(pts[:, 0:2], pts[:, 2:4], pts[:, 4:6])
    ref_i = P.incircle_exact(pts[:, 0:2], pts[:, 2:4], pts[:, 4:6], pts[:, 6:8])
    for row, ro, ri in zip(pts, ref_o, ref_i):
        assert K.orient2d_raw(*row[:6]) == ro
        assert K.incircle_raw(*row) == ri


def test_nextafter_neighbours_against_the_fraction_oracle():
    """Every point within 3 ulps of exactly collinear / cocircular configurations, against tests/oracle.py."""
    rows_o, rows_i = [], []
    for a, b, c in (
        ((0.1, 0.1), (0.3, 0.3), (0.7, 0.7)),
        ((1e15, 3.0), (-1e15, 1.0), (0.0, 2.0)),
        ((2.0**-1000, 0.0), (0.0, 2.0**-1000), (2.0**-1001, 2.0**-1001)),
    ):
        for dx, dy in itertools.product(range(-3, 4), repeat=2):
            rows_o.append((a, b, (float(_nudge(np.array([c[0]]), dx)[0]), float(_nudge(np.array([c[1]]), dy)[0]))))
    for quad in (
        ((0.0, 0.0), (0.3, 0.0), (0.3, 0.7), (0.0, 0.7)),
        ((3.0, 4.0), (-4.0, 3.0), (5.0, 0.0), (0.0, -5.0)),
        ((1e100, 0.0), (0.0, 1e100), (-1e100, 0.0), (0.0, -1e100)),
    ):
        for dx, dy in itertools.product(range(-3, 4), repeat=2):
            d = quad[3]
            rows_i.append(
                quad[:3] + ((float(_nudge(np.array([d[0]]), dx)[0]), float(_nudge(np.array([d[1]]), dy)[0])),)
            )
    for row in rows_o:
        want = oracle.orient(*row)
        assert C.orient2d(*itertools.chain(*row)) in (want, C.UNDECIDED), row  # (0 nudged: subnormals)
        assert P.orient2d_batch(*(np.array([p]) for p in row))[0] == want
    for row in rows_i:
        want = oracle.incircle(*row)
        assert C.incircle(*itertools.chain(*row)) in (want, C.UNDECIDED), row
        assert P.incircle_batch(*(np.array([p]) for p in row))[0] == want
    assert {oracle.orient(*r) for r in rows_o} == {-1, 0, 1} and {oracle.incircle(*r) for r in rows_i} == {-1, 0, 1}


@given(
    hnp.arrays(
        np.float64,
        st.tuples(st.integers(1, 12), st.just(8)),
        elements=st.one_of(
            st.floats(allow_nan=False, allow_infinity=False), st.integers(-4, 4).map(lambda i: i / 10.0)
        ),
    )
)
def test_property_against_the_fraction_oracle(coords):
    for row in coords.tolist():
        a, b, c, d = (tuple(row[i : i + 2]) for i in range(0, 8, 2))
        o, i = C.orient2d(*row[:6]), C.incircle(*row)
        assert o == C.UNDECIDED or o == oracle.orient(a, b, c)
        assert i == C.UNDECIDED or i == oracle.incircle(a, b, c, d)
    np.testing.assert_array_equal(
        P.orient2d_batch(coords[:, 0:2], coords[:, 2:4], coords[:, 4:6]),
        [oracle.orient(*(tuple(r[i : i + 2]) for i in (0, 2, 4))) for r in coords.tolist()],
    )


# ---------------------------------------------------------------------------
# 1e5 random cases


def test_random_uniform(rng):
    n = 40_000
    a, b, c, d = (rng.uniform(-1, 1, (n, 2)) for _ in range(4))
    check_orient(a, b, c)
    check_incircle(a, b, c, d)


def test_random_small_integers_and_tenths(rng):
    n = 30_000
    a, b, c, d = (rng.integers(-3, 4, (n, 2)) * np.where(rng.random((n, 1)) < 0.5, 1.0, 0.1) for _ in range(4))
    ro, _ = check_orient(a, b, c)
    ri, _ = check_incircle(a, b, c, d)
    assert (ro == 0).sum() > 1000 and (ri == 0).sum() > 500


def test_random_wide_exponents(rng):
    n = 30_000
    # one random scale per row, and one per point
    row = 10.0 ** rng.integers(-300, 301, (n, 1))
    a, b, c, d = (rng.uniform(-3, 3, (n, 2)) * row for _ in range(4))
    check_orient(a, b, c)
    check_incircle(a, b, c, d)
    a, b, c, d = (rng.integers(-3, 4, (n, 2)) * 2.0 ** rng.integers(-1074, 1000, (n, 1)) for _ in range(4))
    _, und_o = check_orient(a, b, c)
    _, und_i = check_incircle(a, b, c, d)
    assert und_o > 0 and und_i > 0  # extreme spans do reach the Python path


def test_exact_stage_alone_on_random_rows(rng):
    """The expansion stage, without the filter, on arbitrary (mostly generic) rows."""
    n = 20_000
    a, b, c, d = (rng.uniform(-1, 1, (n, 2)) * 10.0 ** rng.integers(-20, 21, (n, 1)) for _ in range(4))
    out = np.empty(n, dtype=np.int8)
    _exact_stage_orient(a, b, c, out)
    np.testing.assert_array_equal(out, P.orient2d_exact(a, b, c))
    _exact_stage_incircle(a, b, c, d, out)
    np.testing.assert_array_equal(out, P.incircle_exact(a, b, c, d))
    # full-mantissa differences spanning many binades inside one row
    a, b, c, d = (rng.uniform(-1, 1, (n, 2)) * 2.0 ** rng.integers(-200, 200, (n, 2)) for _ in range(4))
    _exact_stage_orient(a, b, c, out)
    np.testing.assert_array_equal(out, P.orient2d_exact(a, b, c))
    _exact_stage_incircle(a, b, c, d, out)
    und = out == K.UNDECIDED
    np.testing.assert_array_equal(out[~und], P.incircle_exact(a, b, c, d)[~und])


# ---------------------------------------------------------------------------
# 1e5 near-degenerate cases


@pytest.mark.parametrize("radius", [5, 25, 65])
def test_near_cocircular_pythagorean(rng, radius):
    ring = _lattice_circle(radius)
    n = 20_000
    idx = np.array([rng.choice(len(ring), 4, replace=False) for _ in range(n)])
    a, b, c, d = (ring[idx[:, k]] for k in range(4))
    # exact translations by dyadic centres and exact power-of-two scalings
    centre = rng.integers(-64, 65, (n, 2)) / 8.0
    scale = 2.0 ** rng.integers(-30, 31, (n, 1))
    a, b, c, d = ((p + centre) * scale for p in (a, b, c, d))
    ref, _ = check_incircle(a, b, c, d)
    assert (ref == 0).all()
    # nudge d by -2..2 ulps in x and in y
    dn = np.column_stack([_nudge(d[:, 0], rng.integers(-2, 3, n)), _nudge(d[:, 1], rng.integers(-2, 3, n))])
    ref, _ = check_incircle(a, b, c, dn)
    assert (ref == 0).sum() < n and (ref == 1).any() and (ref == -1).any()
    # nudge a instead, and scale by 0.1 (inexact, so only nearly cocircular)
    an = np.column_stack([_nudge(a[:, 0], rng.integers(-1, 2, n)), a[:, 1]])
    check_incircle(an, b, c, d)
    check_incircle(a * 0.1, b * 0.1, c * 0.1, d * 0.1)


def test_near_collinear(rng):
    n = 40_000
    slope = rng.uniform(-3, 3, n)
    xs = rng.uniform(-10, 10, (n, 3))
    ys = xs * slope[:, None]  # rounded: nearly collinear
    a, b, c = (np.column_stack([xs[:, k], ys[:, k]]) for k in range(3))
    check_orient(a, b, c)
    cn = np.column_stack([c[:, 0], _nudge(c[:, 1], rng.integers(-3, 4, n))])
    check_orient(a, b, cn)
    # exactly collinear: p + t*u with dyadic p, u and small integer t, then nudged
    p = rng.integers(-1000, 1000, (n, 2)) / 64.0
    u = rng.integers(-1000, 1000, (n, 2)) / 1024.0
    t = rng.integers(-8, 9, (n, 3))
    a, b, c = (p + t[:, k : k + 1] * u for k in range(3))
    ref, _ = check_orient(a, b, c)
    assert (ref == 0).all()
    cn = np.column_stack([_nudge(c[:, 0], rng.integers(-1, 2, n)), _nudge(c[:, 1], rng.integers(-1, 2, n))])
    check_orient(a, b, cn)
    # near-collinear incircle: three nearly collinear points and a fourth
    check_incircle(a, b, cn, rng.uniform(-10, 10, (n, 2)))


# ---------------------------------------------------------------------------
# grids: every axis-aligned rectangle is exactly cocircular


@pytest.mark.parametrize("step", [lambda i: i / 10.0, lambda i: i * 0.001], ids=["i/10", "i*0.001"])
def test_grid_rectangles_and_quads(rng, step):
    n = 30_000
    i0 = rng.integers(0, 1000, n)
    i1 = i0 + rng.integers(1, 30, n)
    j0 = rng.integers(0, 1000, n)
    j1 = j0 + rng.integers(1, 30, n)
    x0, x1, y0, y1 = step(i0), step(i1), step(j0), step(j1)
    a, b, c, d = (np.column_stack(v) for v in ((x0, y0), (x1, y0), (x1, y1), (x0, y1)))
    ref, _ = check_incircle(a, b, c, d)
    assert (ref == 0).all()
    ref, _ = check_incircle(b, c, d, a)
    assert (ref == 0).all()
    # orient2d along grid lines and the exact diagonal y = x: collinear
    ref, _ = check_orient(a, b, np.column_stack([x1 + (x1 - x0), y0]))
    assert (ref == 0).all()
    ref, _ = check_orient(np.column_stack([x0, x0]), np.column_stack([x1, x1]), np.column_stack([y0, y0]))
    assert (ref == 0).all()
    # random quadruples of nearby grid points
    g = [step(rng.integers(0, 8, (n, 2)) + 500) for _ in range(4)]
    check_orient(*g[:3])
    check_incircle(*g)


# ---------------------------------------------------------------------------
# scale sweeps


@pytest.fixture(scope="module")
def sweep_base(rng):
    """A mixed set of 800 rows: cocircular, nudged, grid, random."""
    ring = _lattice_circle(65)
    m = 200
    idx = np.array([rng.choice(len(ring), 4, replace=False) for _ in range(m)])
    circ = [ring[idx[:, k]] for k in range(4)]
    nudged = [p.copy() for p in circ]
    nudged[3] = np.column_stack([_nudge(nudged[3][:, 0], rng.integers(-2, 3, m)), nudged[3][:, 1]])
    i0, j0 = rng.integers(0, 100, (2, m))
    i1, j1 = i0 + rng.integers(1, 9, m), j0 + rng.integers(1, 9, m)
    grid = [np.column_stack(v) / 10.0 for v in ((i0, j0), (i1, j0), (i1, j1), (i0, j1))]
    rand = [rng.uniform(-1, 1, (m, 2)) for _ in range(4)]
    return [np.vstack(parts) for parts in zip(circ, nudged, grid, rand)]


def _sweep(base, factor):
    with np.errstate(over="ignore", under="ignore"):
        pts = [p * factor for p in base]
    ok = np.all([np.isfinite(p).all(axis=1) for p in pts], axis=0)
    pts = [p[ok] for p in pts]
    check_orient(*pts[:3])
    check_incircle(*pts)


@pytest.mark.parametrize("k", list(range(-1000, 1001, 100)) + [-1070, -1060, -1040, -1022, 1010, 1018])
def test_scale_sweep_powers_of_two(sweep_base, k):
    _sweep(sweep_base, 2.0**k)


@pytest.mark.parametrize("k", range(-300, 301, 50))
def test_scale_sweep_powers_of_ten(sweep_base, k):
    _sweep(sweep_base, 10.0**k)


def test_power_of_two_scaling_keeps_signs(sweep_base):
    """Exact scalings within the float range give the unscaled verdicts."""
    ref_o, _ = check_orient(*sweep_base[:3])
    ref_i, _ = check_incircle(*sweep_base)
    for k in (-900, -500, -250, -100, 100, 250, 500, 900):
        pts = [p * 2.0**k for p in sweep_base]
        # rows whose scaling is exact (nudged zeros are subnormal and may flush)
        exact = np.all([((q * 2.0**-k) == p).all(axis=1) for p, q in zip(sweep_base, pts)], axis=0)
        assert exact.mean() > 0.9
        np.testing.assert_array_equal(K.orient2d_batch(*pts[:3])[exact], ref_o[exact])
        np.testing.assert_array_equal(K.incircle_batch(*pts)[exact], ref_i[exact])


# ---------------------------------------------------------------------------
# Shewchuk-style hard fixtures


def _near_diagonal_grid(x0, y0, step=EPS, size=256):
    i, j = np.meshgrid(np.arange(size), np.arange(size), indexing="ij")
    return np.column_stack([x0 + i.ravel() * step, y0 + j.ravel() * step])


@pytest.mark.parametrize(
    "q, r",
    [
        ((12.0, 12.0), (24.0, 24.0)),
        ((17.300000000000001, 17.300000000000001), (24.00000000000005, 24.0000000000000053)),
    ],
)
def test_orient2d_near_diagonal_grid(q, r):
    a = _near_diagonal_grid(0.5, 0.5)
    ref, _ = check_orient(a, np.tile(q, (len(a), 1)), np.tile(r, (len(a), 1)))
    if q == (12.0, 12.0):  # the exact diagonal y = x
        assert set(ref.tolist()) == {-1, 0, 1}


def test_incircle_near_point_of_circle():
    # (0.5, 0.5) lies exactly on the circle through (-0.5, -0.5), (0.5, -0.5), (-0.5, 0.5)
    d = _near_diagonal_grid(0.5 - 128 * EPS, 0.5 - 128 * EPS, step=EPS)
    n = len(d)
    a, b, c = (np.tile(p, (n, 1)) for p in ((-0.5, -0.5), (0.5, -0.5), (-0.5, 0.5)))
    ref, _ = check_incircle(a, b, c, d)
    assert set(ref.tolist()) == {-1, 0, 1}
    # the same around (12, 12) on the circle centred at the origin through (12, -12), (-12, 12), (-12, -12)
    d = _near_diagonal_grid(12.0 - 64 * 2 * 16 * EPS, 12.0 - 64 * 2 * 16 * EPS, step=2 * 16 * EPS, size=128)
    n = len(d)
    a, b, c = (np.tile(p, (n, 1)) for p in ((-12.0, -12.0), (12.0, -12.0), (-12.0, 12.0)))
    ref, _ = check_incircle(a, b, c, d)
    assert set(ref.tolist()) == {-1, 0, 1}


def test_all_permutations_of_degenerate_rows():
    base = [np.array([[0.1, 0.0]]), np.array([[0.3, 0.0]]), np.array([[0.3, 0.7]]), np.array([[0.1, 0.7]])]
    for perm in itertools.permutations(range(4)):
        ref, _ = check_incircle(*(base[k] for k in perm))
        assert ref[0] == 0
    for perm in itertools.permutations(range(3)):
        tri = [np.array([[0.1, 0.1]]), np.array([[0.3, 0.3]]), np.array([[0.7, 0.7]])]
        ref, _ = check_orient(*(tri[k] for k in perm))
        assert ref[0] == 0


# ---------------------------------------------------------------------------
# property: any finite floats (subnormals, -0.0, the largest floats, ...)

_finite_floats = st.one_of(
    st.floats(allow_nan=False, allow_infinity=False),
    st.sampled_from([0.0, -0.0, 5e-324, -5e-324, 2.0**-1022, 1.7976931348623157e308, 0.1, 0.3, 1.0, 65.0]),
    st.integers(-8, 8).map(float),
)


@given(
    hnp.arrays(np.float64, st.tuples(st.integers(1, 40), st.just(8)), elements=_finite_floats),
    st.integers(-1074, 1023),
)
def test_property_any_finite_floats(coords, k):
    with np.errstate(over="ignore", under="ignore"):
        scaled = np.clip(coords * 2.0**k, -1.7976931348623157e308, 1.7976931348623157e308)
    for arr in (coords, scaled):
        arr = np.where(np.isfinite(arr), arr, 1.0)
        check_orient(arr[:, 0:2], arr[:, 2:4], arr[:, 4:6])
        check_incircle(arr[:, 0:2], arr[:, 2:4], arr[:, 4:6], arr[:, 6:8])


# ---------------------------------------------------------------------------
# the sentinel and input validation


def test_documented_undecided_cases_are_resolved_by_the_batch():
    assert K.orient2d_raw(1e-300, 0.0, 1e300, 0.0, 2e300, 1e-300) == K.UNDECIDED
    assert K.incircle_raw(0.0, 0.0, 1.0, 0.0, 0.0, 1.0, 0.5, 1e-300) == K.UNDECIDED
    assert K.incircle_raw(1e80, 0.0, 0.0, 1e80, -1e80, 0.0, 1e-80, 1e-80) == K.UNDECIDED
    _, und = check_orient(np.array([[1e-300, 0.0]]), np.array([[1e300, 0.0]]), np.array([[2e300, 1e-300]]))
    assert und == 1
    _, und = check_incircle(*(np.array([p]) for p in ((0.0, 0.0), (1.0, 0.0), (0.0, 1.0), (0.5, 1e-300))))
    assert und == 1


def test_wide_but_feasible_ranges_are_decided_in_c():
    assert K.orient2d_raw(0.0, 0.0, 1.0, 0.0, 0.5, 1e-300) == 1
    assert K.orient2d_raw(0.0, 0.0, 1.0, 0.0, 0.5, 5e-324) == 1
    assert K.orient2d_raw(0.1, 0.0, 1e300, 0.0, 0.5, 1e-300) == 1
    assert K.incircle_raw(0.0, 0.0, 1.0, 0.0, 0.0, 1.0, 0.5, 1e-140) == 1
    big = 1.7e308
    assert K.incircle_raw(big, 0.0, 0.0, big, -big, 0.0, 0.0, -big) == 0
    assert K.orient2d_raw(-big, -big, 0.0, 0.0, big, big) == 0
    tiny = 5e-324
    assert K.orient2d_raw(0.0, 0.0, tiny, tiny, 3 * tiny, 3 * tiny) == 0
    assert K.incircle_raw(tiny, 0.0, 0.0, tiny, -tiny, 0.0, 0.0, -tiny) == 0


def test_non_finite_input():
    assert K.orient2d_raw(0.0, 0.0, np.inf, 0.0, 1.0, 1.0) == K.UNDECIDED
    assert K.incircle_raw(0.0, 0.0, 1.0, 0.0, 0.0, np.nan, 1.0, 1.0) == K.UNDECIDED
    bad = np.array([[np.nan, 0.0]])
    one = np.array([[1.0, 0.0]])
    with pytest.raises(ValueError):
        K.orient2d_batch(bad, one, one)
    with pytest.raises(ValueError):
        K.incircle_batch(one, bad, one, one)


def test_shapes_and_empty_input():
    e = np.zeros((0, 2))
    assert K.orient2d_batch(e, e, e).shape == (0,)
    assert K.incircle_batch(e, e, e, e).dtype == np.int8
    with pytest.raises(ValueError):
        K.orient2d_batch(np.zeros((3, 2)), np.zeros((2, 2)), np.zeros((3, 2)))
    with pytest.raises(ValueError):  # (the batches broadcast as predicates do: only a last axis of 2)
        K.incircle_batch(np.zeros(3), np.zeros(3), np.zeros(3), np.zeros(3))
    with pytest.raises(TypeError):  # the extension checks its arrays itself
        C.orient2d_rows(np.zeros((3, 2), np.float32), np.zeros((3, 2)), np.zeros((3, 2)), np.empty(3, np.int8))
    # integer and non-contiguous input is converted
    pts = np.arange(24, dtype=np.int64).reshape(3, 8)
    got = K.incircle_batch(pts[:, 0:2], pts[:, 2:4], pts[:, 4:6], pts[:, 6:8])
    np.testing.assert_array_equal(got, P.incircle(pts[:, 0:2], pts[:, 2:4], pts[:, 4:6], pts[:, 6:8]))
