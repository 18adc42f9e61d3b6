"""Exact geometric predicates: the only place in delcheck that compares coordinates.

Each predicate returns a *sign* with a written contract, vectorised over rows.
A float filter with Shewchuk's proven error bound decides every row it can;
the rows it cannot decide are re-evaluated exactly with Python integers.
No verdict therefore depends on round-off.

Exactness of the fallback: every finite float64 is ``M * 2**E`` with an integer
mantissa ``M``. The two determinants and the dot product of :func:`indiametral`
are homogeneous polynomials of the coordinates, so scaling one row by a power
of two keeps its sign. Each row is scaled so that its smallest exponent becomes
0, which turns every coordinate of that row into a Python integer, and the
polynomial is evaluated in integers.

The filter is used only where its error bound holds: every non-zero coordinate
difference must lie in a range where no product can overflow or lose precision
to underflow. Rows outside that range (coordinates near 1e-300 or 1e300, say)
go to the exact path.

>>> import numpy as np
>>> orient2d(np.array([0.0, 0.0]), np.array([1.0, 0.0]), np.array([0.0, 1.0]))
array(1, dtype=int8)
>>> incircle(*np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]))
array(0, dtype=int8)
"""

from __future__ import annotations

from fractions import Fraction

import numpy as np

__all__ = [
    "orient2d",
    "incircle",
    "indiametral",
    "orient2d_scalar",
    "incircle_scalar",
    "orient2d_exact",
    "incircle_exact",
    "indiametral_exact",
    "angle_below",
    "indiametral_scalar",
    "compare_lengths",
    "compare_lengths_exact",
    "filter_stats",
]

_EPS = 2.0**-53
# Shewchuk, "Adaptive Precision Floating-Point Arithmetic and Fast Robust
# Geometric Predicates" (1997), bounds for the first (fast) stage.
_CCW_ERRBOUND_A = (3.0 + 16.0 * _EPS) * _EPS
_ICC_ERRBOUND_A = (10.0 + 96.0 * _EPS) * _EPS
# Non-zero coordinate differences must lie in [2**-k, 2**k] for the filter's
# products (degree 2 for orient2d, degree 4 for incircle) to stay normal floats.
_ORIENT_RANGE = (2.0**-500, 2.0**500)
_INCIRCLE_RANGE = (2.0**-250, 2.0**250)
# compare_lengths: each squared length (a sum of non-negative terms) is within
# about 4 eps of its value, relative; 16 eps (A + B) covers the difference A - B.
_LENGTHS_ERRBOUND = 16.0 * _EPS
# Both are degree 2, like orient2d: the same range keeps every product normal.
_DEGREE2_RANGE = _ORIENT_RANGE

# Counters of the last call, for benchmarks and tests of the filter.
filter_stats = {"orient2d_exact": 0, "incircle_exact": 0, "indiametral_exact": 0, "compare_lengths_exact": 0}


def _rows(*pts: np.ndarray) -> tuple[list[np.ndarray], tuple[int, ...]]:
    arrays = [np.asarray(p, dtype=np.float64) for p in pts]
    shape = np.broadcast_shapes(*(a.shape for a in arrays))
    if shape[-1:] != (2,):
        raise ValueError("points must have a last axis of length 2")
    flat = [np.broadcast_to(a, shape).reshape(-1, 2) for a in arrays]
    return flat, shape[:-1]


def _in_range(diffs: list[np.ndarray], bounds: tuple[float, float]) -> np.ndarray:
    lo, hi = bounds
    ok = np.ones(diffs[0].shape, dtype=bool)
    for d in diffs:
        ad = np.abs(d)
        ok &= (ad == 0.0) | ((ad >= lo) & (ad <= hi))
    return ok


def _as_row_integers(coords: np.ndarray) -> list[np.ndarray]:
    """Columns of ``coords`` (k, m) as exact Python integers, scaled per row.

    Row ``r`` is multiplied by ``2**-E_r`` where ``E_r`` is the smallest binary
    exponent among its non-zero entries, so every entry becomes an integer.
    """
    mant, expo = np.frexp(coords)
    mant_int = (mant * 2.0**53).astype(np.int64)
    expo = expo.astype(np.int64) - 53
    nonzero = mant_int != 0
    big = np.iinfo(np.int64).max
    row_min = np.where(nonzero, expo, big).min(axis=1, keepdims=True)
    row_min = np.where(row_min == big, 0, row_min)
    shift = np.where(nonzero, expo - row_min, 0)
    ints = np.left_shift(mant_int.astype(object), shift.astype(object))
    return [ints[:, j] for j in range(coords.shape[1])]


def _sign(values: np.ndarray) -> np.ndarray:
    return ((values > 0).astype(np.int8) - (values < 0).astype(np.int8)).astype(np.int8)


def orient2d_exact(a: np.ndarray, b: np.ndarray, c: np.ndarray) -> np.ndarray:
    """Exact orientation of rows of points, in integer arithmetic only.

    Parameters
    ----------
    a, b, c : ndarray of float64, shape (k, 2)

    Returns
    -------
    ndarray of int8, shape (k,)
        The sign of ``orient2d``; see :func:`orient2d`.
    """
    a, b, c = (np.asarray(p, dtype=np.float64).reshape(-1, 2) for p in (a, b, c))
    if len(a) == 0:
        return np.zeros(0, dtype=np.int8)
    ax, ay, bx, by, cx, cy = _as_row_integers(np.hstack([a, b, c]))
    det = (ax - cx) * (by - cy) - (ay - cy) * (bx - cx)
    return _sign(det)


def indiametral_exact(a: np.ndarray, b: np.ndarray, c: np.ndarray) -> np.ndarray:
    """Exact diametral-circle test of rows of points, in integer arithmetic only.

    Parameters
    ----------
    a, b, c : ndarray of float64, shape (k, 2)

    Returns
    -------
    ndarray of int8, shape (k,)
        The sign of ``indiametral``; see :func:`indiametral`.
    """
    a, b, c = (np.asarray(p, dtype=np.float64).reshape(-1, 2) for p in (a, b, c))
    if len(a) == 0:
        return np.zeros(0, dtype=np.int8)
    ax, ay, bx, by, cx, cy = _as_row_integers(np.hstack([a, b, c]))
    dot = (ax - cx) * (bx - cx) + (ay - cy) * (by - cy)
    return _sign(-dot)


def incircle_exact(a: np.ndarray, b: np.ndarray, c: np.ndarray, d: np.ndarray) -> np.ndarray:
    """Exact in-circle test of rows of points, in integer arithmetic only.

    Parameters
    ----------
    a, b, c, d : ndarray of float64, shape (k, 2)

    Returns
    -------
    ndarray of int8, shape (k,)
        The sign of ``incircle``; see :func:`incircle`.
    """
    a, b, c, d = (np.asarray(p, dtype=np.float64).reshape(-1, 2) for p in (a, b, c, d))
    if len(a) == 0:
        return np.zeros(0, dtype=np.int8)
    ax, ay, bx, by, cx, cy, dx, dy = _as_row_integers(np.hstack([a, b, c, d]))
    adx, ady = ax - dx, ay - dy
    bdx, bdy = bx - dx, by - dy
    cdx, cdy = cx - dx, cy - dy
    det = (
        (adx * adx + ady * ady) * (bdx * cdy - cdx * bdy)
        + (bdx * bdx + bdy * bdy) * (cdx * ady - adx * cdy)
        + (cdx * cdx + cdy * cdy) * (adx * bdy - bdx * ady)
    )
    return _sign(det)


def _exact_rows(name: str, *rows: np.ndarray) -> np.ndarray:
    """The exact path for rows the filter left undecided: compiled when many (and built), else integers."""
    from . import engine

    many = len(rows[0]) >= engine.COMPILED_EXACT_MIN_ROWS
    compiled = engine.core() if many and name in ("orient2d", "incircle") else None
    if compiled is None:
        if name == "orient2d":
            return orient2d_exact(*rows)
        return incircle_exact(*rows) if name == "incircle" else indiametral_exact(*rows)
    return _batch(compiled, name, rows)


def _batch(compiled, name: str, rows) -> np.ndarray:
    """Rows through ``_core``'s filter and exact stage; the rows it leaves UNDECIDED through integers."""
    pts = [np.ascontiguousarray(p, dtype=np.float64).reshape(-1, 2) for p in rows]
    out = np.empty(len(pts[0]), dtype=np.int8)
    if getattr(compiled, f"{name}_rows")(*pts, out):
        undecided = np.flatnonzero(out == compiled.UNDECIDED)
        sub = [p[undecided] for p in pts]
        if not all(np.isfinite(p).all() for p in sub):
            raise ValueError("coordinates must be finite")
        out[undecided] = (orient2d_exact if name == "orient2d" else incircle_exact)(*sub)
    return out


def orient2d_batch(a: np.ndarray, b: np.ndarray, c: np.ndarray) -> np.ndarray:
    """:func:`orient2d` of rows, every row through the compiled predicate of :mod:`delcheck._core`.

    For tests and benchmarks of the extension: the same signs as
    :func:`orient2d`. Rows it cannot decide go to :func:`orient2d_exact`.

    Raises
    ------
    ImportError
        When the extension is not built.
    ValueError
        If a coordinate of an undecided row is not finite.
    """
    from . import _core

    return _batch(_core, "orient2d", _rows(a, b, c)[0])


def incircle_batch(a: np.ndarray, b: np.ndarray, c: np.ndarray, d: np.ndarray) -> np.ndarray:
    """:func:`incircle` of rows, every row through the compiled predicate of :mod:`delcheck._core`.

    As :func:`orient2d_batch`, with :func:`incircle_exact` for undecided rows.
    """
    from . import _core

    return _batch(_core, "incircle", _rows(a, b, c, d)[0])


def _two_products_sign(left: np.ndarray, right: np.ndarray, diffs: list[np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
    """The sign of ``left - right``, two float products of float coordinate differences, where it is proven.

    Shewchuk's orient2d bound: the computed difference is within
    ``_CCW_ERRBOUND_A * (|left| + |right|)`` of the exact value of the same
    expression in the exact differences, when every non-zero difference of
    ``diffs`` is in ``_ORIENT_RANGE``. Two products that are both exactly
    zero there have exact factors with a zero (a difference rounds to zero
    only when it is zero): the sign is 0. Returns the signs (0 where not
    decided) and the decided mask.
    """
    det = left - right
    errbound = _CCW_ERRBOUND_A * (np.abs(left) + np.abs(right))
    decided = ((np.abs(det) > errbound) | ((left == 0.0) & (right == 0.0))) & _in_range(diffs, _ORIENT_RANGE)
    return np.where(decided, np.sign(det), 0).astype(np.int8), decided


def orient2d(a: np.ndarray, b: np.ndarray, c: np.ndarray) -> np.ndarray:
    """Orientation of the triangle ``(a, b, c)``.

    Contract: ``+1`` when ``a, b, c`` turn counter-clockwise (``c`` is left of
    the directed line ``a -> b``), ``-1`` when clockwise, ``0`` when exactly
    collinear. Exact for every finite float64 input.

    Parameters
    ----------
    a, b, c : array_like of float64, shape (..., 2)
        Broadcast against each other.

    Returns
    -------
    ndarray of int8, shape (...)

    Examples
    --------
    >>> import numpy as np
    >>> orient2d([0.0, 0.0], [1.0, 1.0], [[2.0, 2.0], [2.0, 3.0], [3.0, 2.0]])
    array([ 0,  1, -1], dtype=int8)
    """
    (a, b, c), shape = _rows(a, b, c)
    with np.errstate(all="ignore"):  # overflow and NaN are handled by the range guard
        return _orient2d_rows(a, b, c).reshape(shape)


def _orient2d_rows(a: np.ndarray, b: np.ndarray, c: np.ndarray) -> np.ndarray:
    acx, acy = a[:, 0] - c[:, 0], a[:, 1] - c[:, 1]
    bcx, bcy = b[:, 0] - c[:, 0], b[:, 1] - c[:, 1]
    result, decided = _two_products_sign(acx * bcy, acy * bcx, [acx, acy, bcx, bcy])
    undecided = np.flatnonzero(~decided)
    filter_stats["orient2d_exact"] = len(undecided)
    if len(undecided):
        result[undecided] = _exact_rows("orient2d", a[undecided], b[undecided], c[undecided])
    return result


def indiametral(a: np.ndarray, b: np.ndarray, c: np.ndarray) -> np.ndarray:
    """Position of ``c`` relative to the circle with diameter ``ab`` (the Gabriel test of edge ``ab``).

    Contract: ``+1`` when ``c`` is strictly inside the circle whose diameter
    is the segment ``ab`` (the angle ``acb`` is obtuse: ``(a - c) . (b - c) < 0``),
    ``0`` when exactly on it (a right angle at ``c``, or ``c`` equal to ``a``
    or ``b``), ``-1`` when strictly outside. Symmetric in ``a`` and ``b``,
    independent of orientation. Exact for every finite float64 input: the dot
    product has the form of :func:`orient2d`'s determinant (two products of
    coordinate differences), so the same filter decides it, and what it cannot
    prove is evaluated in integers.

    Parameters
    ----------
    a, b, c : array_like of float64, shape (..., 2)
        Broadcast against each other.

    Returns
    -------
    ndarray of int8, shape (...)

    Examples
    --------
    >>> import numpy as np
    >>> indiametral([0.0, 0.0], [2.0, 0.0], [[1.0, 0.5], [1.0, 1.0], [1.0, 2.0]])
    array([ 1,  0, -1], dtype=int8)
    """
    (a, b, c), shape = _rows(a, b, c)
    with np.errstate(all="ignore"):  # overflow and NaN are handled by the range guard
        return _indiametral_rows(a, b, c).reshape(shape)


def _indiametral_rows(a: np.ndarray, b: np.ndarray, c: np.ndarray) -> np.ndarray:
    acx, acy = a[:, 0] - c[:, 0], a[:, 1] - c[:, 1]
    bcx, bcy = b[:, 0] - c[:, 0], b[:, 1] - c[:, 1]
    # -(a - c).(b - c) = (-acx * bcx) - (acy * bcy); the negation is exact.
    result, decided = _two_products_sign(-(acx * bcx), acy * bcy, [acx, acy, bcx, bcy])
    undecided = np.flatnonzero(~decided)
    filter_stats["indiametral_exact"] = len(undecided)
    if len(undecided):
        result[undecided] = _exact_rows("indiametral", a[undecided], b[undecided], c[undecided])
    return result


def incircle(a: np.ndarray, b: np.ndarray, c: np.ndarray, d: np.ndarray) -> np.ndarray:
    """Position of ``d`` relative to the circle through ``a, b, c``.

    Contract: for ``a, b, c`` in counter-clockwise order, ``+1`` when ``d`` is
    strictly inside their circumcircle, ``-1`` when strictly outside, ``0``
    when the four points are exactly cocircular. The sign flips when
    ``a, b, c`` are clockwise. Exact for every finite float64 input.

    Parameters
    ----------
    a, b, c, d : array_like of float64, shape (..., 2)
        Broadcast against each other.

    Returns
    -------
    ndarray of int8, shape (...)

    Examples
    --------
    >>> import numpy as np
    >>> a, b, c = [0.0, 0.0], [1.0, 0.0], [0.0, 1.0]
    >>> incircle(a, b, c, [[0.5, 0.5], [1.0, 1.0], [2.0, 2.0]])
    array([ 1,  0, -1], dtype=int8)
    """
    (a, b, c, d), shape = _rows(a, b, c, d)
    with np.errstate(all="ignore"):  # overflow and NaN are handled by the range guard
        return _incircle_rows(a, b, c, d).reshape(shape)


def _incircle_filter(adx, ady, bdx, bdy, cdx, cdy):
    """The in-circle determinant in floats and Shewchuk's bound on its error, from the differences to ``d``.

    For float64 arrays and Python floats alike (``abs`` is ``np.abs`` on
    arrays): :func:`incircle` and :func:`incircle_scalar` share it. The bound
    holds where every non-zero difference is in ``_INCIRCLE_RANGE``.
    """
    bdxcdy, cdxbdy = bdx * cdy, cdx * bdy
    cdxady, adxcdy = cdx * ady, adx * cdy
    adxbdy, bdxady = adx * bdy, bdx * ady
    alift = adx * adx + ady * ady
    blift = bdx * bdx + bdy * bdy
    clift = cdx * cdx + cdy * cdy
    det = alift * (bdxcdy - cdxbdy) + blift * (cdxady - adxcdy) + clift * (adxbdy - bdxady)
    permanent = (
        (abs(bdxcdy) + abs(cdxbdy)) * alift + (abs(cdxady) + abs(adxcdy)) * blift + (abs(adxbdy) + abs(bdxady)) * clift
    )
    return det, _ICC_ERRBOUND_A * permanent


def _incircle_rows(a: np.ndarray, b: np.ndarray, c: np.ndarray, d: np.ndarray) -> np.ndarray:
    adx, ady = a[:, 0] - d[:, 0], a[:, 1] - d[:, 1]
    bdx, bdy = b[:, 0] - d[:, 0], b[:, 1] - d[:, 1]
    cdx, cdy = c[:, 0] - d[:, 0], c[:, 1] - d[:, 1]
    det, errbound = _incircle_filter(adx, ady, bdx, bdy, cdx, cdy)
    decided = (np.abs(det) > errbound) & _in_range([adx, ady, bdx, bdy, cdx, cdy], _INCIRCLE_RANGE)
    result = np.where(decided, np.sign(det), 0).astype(np.int8)
    undecided = np.flatnonzero(~decided)
    filter_stats["incircle_exact"] = len(undecided)
    if len(undecided):
        result[undecided] = _exact_rows("incircle", a[undecided], b[undecided], c[undecided], d[undecided])
    return result


def orient2d_scalar(ax: float, ay: float, bx: float, by: float, cx: float, cy: float) -> int:
    """:func:`orient2d` for one triple of points, without numpy overhead.

    Same contract as :func:`orient2d`; for sequential algorithms such as the
    convex hull's monotone chain.

    >>> orient2d_scalar(0.0, 0.0, 1.0, 0.0, 0.5, 1e-300)
    1
    """
    acx, acy, bcx, bcy = ax - cx, ay - cy, bx - cx, by - cy
    sign = _two_products_sign_scalar(acx * bcy, acy * bcx, (acx, acy, bcx, bcy))
    if sign is not None:
        return sign
    ia = _scalar_integers((ax, ay, bx, by, cx, cy))
    exact = (ia[0] - ia[4]) * (ia[3] - ia[5]) - (ia[1] - ia[5]) * (ia[2] - ia[4])
    return (exact > 0) - (exact < 0)


def _scalar_integers(values: tuple[float, ...]) -> list[int]:
    """:func:`_as_row_integers` for one row: the floats times one power of two that makes them all integers.

    Raises ``ValueError`` / ``OverflowError`` for NaN / infinity, as ``Fraction`` does.
    """
    ratios = [v.as_integer_ratio() for v in values]
    scale = max(d for _, d in ratios)  # every denominator is a power of two
    return [n * (scale // d) for n, d in ratios]


def _two_products_sign_scalar(left: float, right: float, diffs: tuple[float, ...]) -> int | None:
    """:func:`_two_products_sign` for one row: the sign of ``left - right``, or None where not proven."""
    lo, hi = _ORIENT_RANGE
    for d in diffs:
        if not (lo <= abs(d) <= hi or d == 0.0):
            return None
    det = left - right
    if abs(det) > _CCW_ERRBOUND_A * (abs(left) + abs(right)):
        return 1 if det > 0 else -1
    if left == 0.0 and right == 0.0:
        return 0
    return None


def incircle_scalar(ax: float, ay: float, bx: float, by: float, cx: float, cy: float, dx: float, dy: float) -> int:
    """:func:`incircle` for one quadruple of points, without numpy overhead.

    Same contract and the same filter as :func:`incircle`; what the filter
    cannot prove is evaluated exactly in integers.

    >>> incircle_scalar(0.0, 0.0, 1.0, 0.0, 0.0, 1.0, 1.0, 1.0)
    0
    >>> incircle_scalar(0.0, 0.0, 1.0, 0.0, 0.0, 1.0, 0.5, 0.5 + 1e-300)
    1
    """
    adx, ady = ax - dx, ay - dy
    bdx, bdy = bx - dx, by - dy
    cdx, cdy = cx - dx, cy - dy
    lo, hi = _INCIRCLE_RANGE
    for d in (adx, ady, bdx, bdy, cdx, cdy):
        if not (lo <= abs(d) <= hi or d == 0.0):
            break
    else:
        det, errbound = _incircle_filter(adx, ady, bdx, bdy, cdx, cdy)
        if abs(det) > errbound:
            return 1 if det > 0 else -1
    ia = _scalar_integers((ax, ay, bx, by, cx, cy, dx, dy))
    xa, ya, xb, yb, xc, yc = (ia[i] - ia[6 + (i & 1)] for i in range(6))
    exact = (
        (xa * xa + ya * ya) * (xb * yc - xc * yb)
        + (xb * xb + yb * yb) * (xc * ya - xa * yc)
        + (xc * xc + yc * yc) * (xa * yb - xb * ya)
    )
    return (exact > 0) - (exact < 0)


# angle_below: |computed - exact| of d*d - c*P is below 21 eps P to first
# order (d: 4 eps of |ux vx| + |uy vy| <= sqrt(P); P: 8 eps; c rounded: eps);
# 64 eps covers that and the second-order terms with room to spare. Past the
# bound d*d > 64 eps P, so |d| > 8 sqrt(eps P) dwarfs d's own error
# (4 eps sqrt(P)) and the sign of the computed d is right too.
_ANGLE_ERRBOUND = 64.0 * _EPS


def angle_below(apex: np.ndarray, b: np.ndarray, c: np.ndarray, cos2: Fraction) -> np.ndarray:
    """Whether the angle at ``apex`` of the triangle ``(apex, b, c)`` is below a threshold.

    Contract: True exactly when the angle between ``b - apex`` and ``c - apex``
    is strictly smaller than the angle ``t`` in [0, 90] degrees whose squared
    cosine is ``cos2``, i.e. when ``d = (b - apex) . (c - apex) > 0`` and
    ``d**2 > cos2 * |b - apex|**2 * |c - apex|**2``. Exact for every finite
    float64 input and every rational ``cos2`` in [0, 1]: the float filter
    decides what its error bound proves, and the other rows are evaluated in
    integers. Degenerate angles (``b`` or ``c`` at ``apex``) are never below.

    Parameters
    ----------
    apex, b, c : array_like of float64, shape (..., 2)
        Broadcast against each other.
    cos2 : fractions.Fraction or int
        The threshold's squared cosine, in [0, 1].

    Returns
    -------
    ndarray of bool, shape (...)

    Examples
    --------
    >>> import numpy as np
    >>> from fractions import Fraction
    >>> apex, b = [0.0, 0.0], [1.0, 0.0]
    >>> angle_below(apex, b, [[1.0, 1.0], [1.0, 0.5], [0.0, 1.0]], Fraction(1, 2))  # below 45 degrees?
    array([False,  True, False])
    """
    cos2 = Fraction(cos2)
    if not 0 <= cos2 <= 1:
        raise ValueError("cos2 must lie in [0, 1]")
    (apex, b, c), shape = _rows(apex, b, c)
    with np.errstate(all="ignore"):  # overflow and NaN are handled by the range guard
        return _angle_below_rows(apex, b, c, cos2).reshape(shape)


def _angle_below_rows(apex: np.ndarray, b: np.ndarray, c: np.ndarray, cos2: Fraction) -> np.ndarray:
    ux, uy = b[:, 0] - apex[:, 0], b[:, 1] - apex[:, 1]
    vx, vy = c[:, 0] - apex[:, 0], c[:, 1] - apex[:, 1]
    dot = ux * vx + uy * vy
    lengths = (ux * ux + uy * uy) * (vx * vx + vy * vy)
    margin = dot * dot - float(cos2) * lengths
    decided = (np.abs(margin) > _ANGLE_ERRBOUND * lengths) & _in_range([ux, uy, vx, vy], _INCIRCLE_RANGE)
    result = decided & (dot > 0) & (margin > 0)
    undecided = np.flatnonzero(~decided)
    if len(undecided):
        result[undecided] = _angle_below_exact(apex[undecided], b[undecided], c[undecided], cos2)
    return result


def _angle_below_exact(apex: np.ndarray, b: np.ndarray, c: np.ndarray, cos2: Fraction) -> np.ndarray:
    """:func:`angle_below` in integer arithmetic: rows scaled by a power of two (both sides have degree 4)."""
    ax, ay, bx, by, cx, cy = _as_row_integers(np.hstack([apex, b, c]))
    ux, uy, vx, vy = bx - ax, by - ay, cx - ax, cy - ay
    dot = ux * vx + uy * vy
    lengths = (ux * ux + uy * uy) * (vx * vx + vy * vy)
    p, q = cos2.numerator, cos2.denominator
    below = [bool(d > 0 and q * d * d > p * n) for d, n in zip(dot.tolist(), lengths.tolist())]
    return np.array(below, dtype=bool)


def indiametral_scalar(ax: float, ay: float, bx: float, by: float, cx: float, cy: float) -> int:
    """:func:`indiametral` for one triple of points, without numpy overhead.

    Same contract and the same filter as :func:`indiametral`.

    >>> indiametral_scalar(0.0, 0.0, 2.0, 0.0, 1.0, 1.0)
    0
    """
    acx, acy, bcx, bcy = ax - cx, ay - cy, bx - cx, by - cy
    # -(a - c).(b - c) = (-acx * bcx) - (acy * bcy), as in _indiametral_rows.
    sign = _two_products_sign_scalar(-(acx * bcx), acy * bcy, (acx, acy, bcx, bcy))
    if sign is not None:
        return sign
    fa = [Fraction(x) for x in (ax, ay, bx, by, cx, cy)]
    exact = (fa[0] - fa[4]) * (fa[2] - fa[4]) + (fa[1] - fa[5]) * (fa[3] - fa[5])
    return (exact < 0) - (exact > 0)


def _check_weight(weight: float) -> int:
    k = np.log2(weight) if weight > 0 else None
    if k is None or k != int(k) or not -8 <= k <= 8:
        raise ValueError(f"weight must be a power of two between 2**-8 and 2**8, not {weight!r}")
    return int(k)


def compare_lengths_exact(
    a: np.ndarray, b: np.ndarray, c: np.ndarray, d: np.ndarray, weight: float = 1.0
) -> np.ndarray:
    """Exact :func:`compare_lengths` of rows of points, in integer arithmetic only.

    Parameters
    ----------
    a, b, c, d : ndarray of float64, shape (k, 2)
    weight : float
        As for :func:`compare_lengths`.

    Returns
    -------
    ndarray of int8, shape (k,)
    """
    k = _check_weight(weight)
    a, b, c, d = (np.asarray(p, dtype=np.float64).reshape(-1, 2) for p in (a, b, c, d))
    if len(a) == 0:
        return np.zeros(0, dtype=np.int8)
    ax, ay, bx, by, cx, cy, dx, dy = _as_row_integers(np.hstack([a, b, c, d]))
    first = (ax - bx) * (ax - bx) + (ay - by) * (ay - by)
    second = (cx - dx) * (cx - dx) + (cy - dy) * (cy - dy)
    # weight = 2**k: multiply the other side by 2**-k instead when k < 0 (integers stay integers).
    return _sign(first * (1 << k) - second) if k >= 0 else _sign(first - second * (1 << -k))


def compare_lengths(a: np.ndarray, b: np.ndarray, c: np.ndarray, d: np.ndarray, weight: float = 1.0) -> np.ndarray:
    """Compare the squared lengths of the segments ``a b`` and ``c d``.

    Contract: the sign of ``weight * |a - b|^2 - |c - d|^2``: ``+1`` when
    ``a b`` (weighted) is the longer, ``-1`` when ``c d`` is, ``0`` when they
    are exactly equal. ``weight`` is a power of two between ``2**-8`` and
    ``2**8`` (so weighting is exact): ``weight=4`` compares ``|a - b|`` with
    ``|c - d| / 2``. Exact for every finite float64 input.

    Parameters
    ----------
    a, b, c, d : array_like of float64, shape (..., 2)
        Broadcast against each other.
    weight : float

    Returns
    -------
    ndarray of int8, shape (...)

    Examples
    --------
    >>> compare_lengths([0.0, 0.0], [[3.0, 4.0], [1.0, 1.0]], [0.0, 0.0], [5.0, 0.0])
    array([ 0, -1], dtype=int8)
    >>> compare_lengths([0.0, 0.0], [1.0, 0.0], [0.0, 0.0], [2.0, 0.0], weight=4)
    array(0, dtype=int8)
    """
    _check_weight(weight)
    (a, b, c, d), shape = _rows(a, b, c, d)
    with np.errstate(all="ignore"):  # overflow and NaN are handled by the range guard
        abx, aby = a[:, 0] - b[:, 0], a[:, 1] - b[:, 1]
        cdx, cdy = c[:, 0] - d[:, 0], c[:, 1] - d[:, 1]
        first = weight * (abx * abx + aby * aby)
        second = cdx * cdx + cdy * cdy
        v = first - second
        in_range = _in_range([abx, aby, cdx, cdy], _DEGREE2_RANGE)
        decided = (np.abs(v) > _LENGTHS_ERRBOUND * (first + second)) & in_range
        # In range, a squared length is exactly zero only when its differences are.
        decided |= (first == 0.0) & (second == 0.0) & in_range
    result = np.where(decided, np.sign(v), 0).astype(np.int8)
    undecided = np.flatnonzero(~decided)
    filter_stats["compare_lengths_exact"] = len(undecided)
    if len(undecided):
        result[undecided] = compare_lengths_exact(a[undecided], b[undecided], c[undecided], d[undecided], weight)
    return result.reshape(shape)
