"""Exact orientation and in-circle predicates compiled with numba.

Why numba is here
-----------------
The flip loop, the insertion and the walks of repair
(:mod:`delcheck._repair_kernels`) need exact predicates *inside a compiled
loop*, one call at a time, with the next call depending on the last verdict;
those loops are still numba, so they call these kernels. The check and
:mod:`delcheck.predicates` use the C extension :mod:`delcheck._core` instead,
a port of this module (``tests/test_core.py`` checks that the two answer
alike, row for row).

This module gives scalar kernels usable from other ``@njit`` code, plus
array wrappers. Every kernel is ``@njit(cache=True, nogil=True)``.

Contracts
---------
``orient2d_nb(ax, ay, bx, by, cx, cy)`` returns ``+1`` when ``a, b, c`` turn
counter-clockwise, ``-1`` when clockwise, ``0`` when exactly collinear.
``incircle_nb(ax, ay, bx, by, cx, cy, dx, dy)`` returns, for ``a, b, c``
counter-clockwise, ``+1`` when ``d`` is strictly inside their circumcircle,
``-1`` when strictly outside, ``0`` when the four points are exactly cocircular
(the sign flips for clockwise ``a, b, c``). These are the contracts of
:func:`delcheck.predicates.orient2d` and :func:`delcheck.predicates.incircle`.

Both kernels may instead return :data:`UNDECIDED` (``2``), meaning "call the
Python-integer path" (:func:`~delcheck.predicates.orient2d_exact` /
:func:`~delcheck.predicates.incircle_exact`). The batch wrappers do that
themselves, so their results are always in ``{-1, 0, 1}``.

Method
------
1. *Float filter*: exactly the first stage of :mod:`delcheck.predicates`, with
   the same error bounds (Shewchuk's ``ccwerrboundA`` / ``iccerrboundA``) and
   the same range guard (every non-zero coordinate difference within
   ``[2**-500, 2**500]`` for orient2d, ``[2**-250, 2**250]`` for incircle).
2. *Exact stage*, for the rows the filter cannot decide: Shewchuk's
   floating-point expansion arithmetic (``Two_Sum``, ``Two_Diff``,
   ``Two_Product`` via a fused multiply-add, ``fast_expansion_sum_zeroelim``,
   ``scale_expansion_zeroelim``, ``compress``). Coordinate differences are
   formed exactly as two-component expansions of the *raw* coordinates, and
   the determinant (``acx*bcy - acy*bcx``, resp. ``alift*bc + blift*ca +
   clift*ab``) is evaluated as a product-of-expansions, compressed after every
   step so that "nice" inputs (grids, binary fractions) stay short. The stage
   is not adaptive: it always computes the exact determinant, which is what
   the exactly-cocircular rows need anyway. ``llvm.fma.f64`` is correctly
   rounded on every target (a hardware FMA, else libm's ``fma``), and no
   other expression is contracted into an FMA (numba sets no fast-math flags).

When the exact stage is exact, and when the sentinel is returned
--------------------------------------------------------------------
Expansion arithmetic is exact only while no intermediate overflows or loses
bits below the subnormal grid ``2**-1074``. The exact stage therefore tracks,
for every node of its evaluation tree, a pair ``(L, H)``: the node's
components are integer multiples of ``2**L`` and smaller than ``2**H``.

* Leaves are the exact coordinate differences (``x + y`` from ``Two_Diff``):
  ``L`` is the exponent of the lowest set bit of ``x`` and ``y``, ``H`` the
  ``frexp`` exponent of ``x``.
* A product adds the bounds (``H1 + H2 + 2``); a sum takes ``min L`` and
  ``max H + 1``. orient2d has nodes of degree 1 and 2 (``acx*bcy``,
  ``acy*bcx``, their difference); incircle of degree 1, 2 (the squares, the
  lifts, the cross products) and 4 (``lift*cross`` and the running sum).
* Multiplying every coordinate by ``2**s`` (exact, and neither sign changes:
  both determinants are homogeneous) moves a degree-``n`` node to
  ``(L + n*s, H + n*s)``. The kernel needs ``L + n*s >= -1074`` and
  ``H + n*s <= 1020`` at every node, and uses the feasible ``s`` nearest 0.

Calls whose non-zero coordinates all lie in ``[2**-485, 2**500)`` (orient2d)
or ``[2**-216, 2**250)`` (incircle) satisfy this with ``s = 0`` and skip the
bookkeeping. If some coordinate reaches ``2**1022``, all are first multiplied
by 1/4 so that differences cannot overflow (this needs every coordinate's
lowest set bit ``>= 2**-1072``).

The kernels return :data:`UNDECIDED` (2) exactly when the float filter fails
and either (a) no integer ``s`` satisfies every node, or (b) the 1/4 prescaling
would be inexact, or (c) a coordinate is NaN or infinite (outside the
contract; the batch wrappers raise ``ValueError`` for such rows). Neither (a)
nor (b) can happen when the largest non-zero ``|coordinate|`` of the call is at
most ``2**983`` (orient2d) / ``2**464`` (incircle) times the smallest, so
``UNDECIDED`` needs coordinates spanning more than about 296 (orient2d) / 139
(incircle) decimal orders of magnitude within one call, in a way that tiny
bits meet tiny bits in a product: for example ``orient2d((1e-300, 0), (1e300,
0), (2e300, 1e-300))``, ``incircle((0, 0), (1, 0), (0, 1), (0.5, 1e-300))`` or
``incircle((1e80, 0), (0, 1e80), (-1e80, 0), (1e-80, 1e-80))``. Wide ranges are
often still decided, e.g. ``orient2d((0, 0), (1, 0), (0.5, 1e-300))`` or
``incircle((0, 0), (1, 0), (0, 1), (0.5, 1e-140))``.

>>> orient2d_nb(0.0, 0.0, 1.0, 0.0, 0.5, 1e-300)
1
>>> incircle_nb(0.0, 0.0, 0.3, 0.0, 0.3, 0.7, 0.0, 0.7)
0
>>> orient2d_nb(1e-300, 0.0, 1e300, 0.0, 2e300, 1e-300)
2
"""

from __future__ import annotations

import math

import numpy as np
from llvmlite import ir
from numba import njit
from numba.core import cgutils, types
from numba.extending import intrinsic

from . import predicates as _predicates

__all__ = [
    "UNDECIDED",
    "WORKSPACE_SIZE",
    "orient2d_nb",
    "incircle_nb",
    "orient2d_nb_ws",
    "incircle_nb_ws",
    "orient2d_nb_plain_ws",
    "incircle_nb_plain_ws",
    "plain_range",
    "workspace",
    "orient2d_batch",
    "incircle_batch",
]

UNDECIDED = 2
"""Kernel result meaning "not decided here: use the Python-integer path"."""


@intrinsic
def _prefetch(typingctx, arr, idx):
    """Ask the CPU to fetch ``arr[idx]`` (row ``idx`` of a 2-d array) into cache: no effect on results.

    The LLVM ``llvm.prefetch`` hint, for the compiled loops of
    :mod:`delcheck._fastcheck` and :mod:`delcheck._repair_kernels`, whose random
    reads wait on memory; ``idx`` must be in range.
    """
    if not isinstance(arr, types.Array):
        return None
    sig = types.void(arr, types.intp)

    def codegen(context, builder, signature, args):
        aryty = signature.args[0]
        ary = context.make_array(aryty)(context, builder, args[0])
        ptr = cgutils.get_item_pointer(context, builder, aryty, ary, [args[1]], wraparound=False)
        i8p = ir.IntType(8).as_pointer()
        i32 = ir.IntType(32)
        fn = cgutils.get_or_insert_function(
            builder.module, ir.FunctionType(ir.VoidType(), [i8p, i32, i32, i32]), "llvm.prefetch.p0"
        )
        # read, high temporal locality, data cache
        builder.call(fn, [builder.bitcast(ptr, i8p), ir.Constant(i32, 0), ir.Constant(i32, 3), ir.Constant(i32, 1)])
        return context.get_dummy_value()

    return sig, codegen


# Literal copies of delcheck.predicates' constants (numba freezes globals into
# the on-disk cache, which is keyed on this file; tests assert they agree).
_EPS = 1.1102230246251565e-16  # 2**-53
_CCW_ERRBOUND_A = (3.0 + 16.0 * _EPS) * _EPS
_ICC_ERRBOUND_A = (10.0 + 96.0 * _EPS) * _EPS
_ORIENT_LO = 3.054936363499605e-151  # 2**-500
_ORIENT_HI = 3.273390607896142e150  # 2**500
_INCIRCLE_LO = 5.527147875260445e-76  # 2**-250
_INCIRCLE_HI = 1.8092513943330656e75  # 2**250

# Exponent windows of the exact stage (see the module docstring).
_ORIENT_TMIN = -537
_ORIENT_EMAX = 500
_INCIRCLE_TMIN = -268
_INCIRCLE_EMAX = 250
_ORIENT_QUICK_LO = 2.0 ** (_ORIENT_TMIN + 52)
_ORIENT_QUICK_HI = 2.0**_ORIENT_EMAX
_INCIRCLE_QUICK_LO = 2.0 ** (_INCIRCLE_TMIN + 52)
_INCIRCLE_QUICK_HI = 2.0**_INCIRCLE_EMAX
_NO_SHIFT = 1 << 30  # no power of two makes the evaluation exact

_FILTER_FAIL = 3  # internal: the float filter did not decide

# Workspace layout (float64 slots). Expansion lengths are worst cases: a
# difference has <= 2 components, a product of expansions of lengths m and n
# has <= 2*m*n, a sum has <= m + n. orient2d uses slots 0..51 only.
_W_ADX = 0  # 6 differences x 2
_W_ADY = 2
_W_BDX = 4
_W_BDY = 6
_W_CDX = 8
_W_CDY = 10
_W_P = 12  # product of differences, 8
_W_Q = 20  # product of differences, 8
_W_ALIFT = 28  # 3 lifts x 16
_W_BLIFT = 44
_W_CLIFT = 60
_W_BC = 76  # 3 cross terms x 16
_W_CA = 92
_W_AB = 108
_W_SCL = 124  # scaled expansion, 2 * 16
_W_ACC = 156  # product accumulator, 512
_W_M1 = 668  # product, 512
_W_M2 = 1180  # product, 512
_W_S1 = 1692  # sum of two products, 1024
_W_S2 = 2716  # sum of three products, 1536
WORKSPACE_SIZE = 4252
"""Length of the float64 scratch array the ``*_ws`` kernels need."""


# ---------------------------------------------------------------------------
# Intrinsics: fused multiply-add, and a raw data pointer. Expansion helpers
# take a pointer plus integer offsets rather than array views, which keeps the
# exact stage free of reference counting (views cost an atomic incref/decref
# per call). The caller keeps the workspace array alive.


@intrinsic
def _fma(typingctx, a, b, c):
    """``a*b + c`` with a single rounding (LLVM ``llvm.fma.f64``)."""
    if not all(isinstance(t, types.Float) for t in (a, b, c)):
        return None
    sig = types.float64(types.float64, types.float64, types.float64)

    def codegen(context, builder, signature, args):
        fnty = ir.FunctionType(ir.DoubleType(), [ir.DoubleType()] * 3)
        fn = cgutils.get_or_insert_function(builder.module, fnty, "llvm.fma.f64")
        return builder.call(fn, args)

    return sig, codegen


@intrinsic
def _data_ptr(typingctx, arr):
    """Pointer to the first element of a float64 array."""
    if not (isinstance(arr, types.Array) and arr.dtype == types.float64):
        return None
    sig = types.CPointer(types.float64)(arr)

    def codegen(context, builder, signature, args):
        return context.make_array(signature.args[0])(context, builder, args[0]).data

    return sig, codegen


# ---------------------------------------------------------------------------
# Error-free transformations


@njit(cache=True, nogil=True)
def _two_sum(a, b):
    x = a + b
    bvirt = x - a
    avirt = x - bvirt
    return x, (a - avirt) + (b - bvirt)


@njit(cache=True, nogil=True)
def _fast_two_sum(a, b):
    # Requires |a| >= |b| (or a == 0).
    x = a + b
    return x, b - (x - a)


@njit(cache=True, nogil=True)
def _two_diff(a, b):
    x = a - b
    bvirt = a - x
    avirt = x + bvirt
    return x, (a - avirt) + (bvirt - b)


@njit(cache=True, nogil=True)
def _two_product(a, b):
    x = a * b
    return x, _fma(a, b, -x)


# ---------------------------------------------------------------------------
# Expansion arithmetic (Shewchuk 1997). An expansion lives in the workspace at
# pointer ``p`` as (offset, length): components non-overlapping, in increasing
# magnitude, zero components eliminated, except that the value zero is the
# one-component expansion [0].


@njit(cache=True, nogil=True)
def _diff_expansion(a, b, p, ho):
    """p[ho:] = a - b exactly; returns the length (1 or 2)."""
    x, y = _two_diff(a, b)
    if y != 0.0:
        p[ho] = y
        p[ho + 1] = x
        return 2
    p[ho] = x
    return 1


@njit(cache=True, nogil=True)
def _copy(p, eo, elen, ho):
    for i in range(elen):
        p[ho + i] = p[eo + i]
    return elen


@njit(cache=True, nogil=True)
def _sum(p, eo, elen, fo, flen, ho):
    """fast_expansion_sum_zeroelim: p[ho:] = e + f; returns the length."""
    if elen == 1 and p[eo] == 0.0:
        return _copy(p, fo, flen, ho)
    if flen == 1 and p[fo] == 0.0:
        return _copy(p, eo, elen, ho)
    eend = eo + elen
    fend = fo + flen
    ei = eo
    fi = fo
    enow = p[ei]
    fnow = p[fi]
    hi = ho
    if (fnow > enow) == (fnow > -enow):
        q = enow
        ei += 1
        if ei < eend:
            enow = p[ei]
    else:
        q = fnow
        fi += 1
        if fi < fend:
            fnow = p[fi]
    if ei < eend and fi < fend:
        if (fnow > enow) == (fnow > -enow):
            q, hh = _fast_two_sum(enow, q)
            ei += 1
            if ei < eend:
                enow = p[ei]
        else:
            q, hh = _fast_two_sum(fnow, q)
            fi += 1
            if fi < fend:
                fnow = p[fi]
        if hh != 0.0:
            p[hi] = hh
            hi += 1
        while ei < eend and fi < fend:
            if (fnow > enow) == (fnow > -enow):
                q, hh = _two_sum(q, enow)
                ei += 1
                if ei < eend:
                    enow = p[ei]
            else:
                q, hh = _two_sum(q, fnow)
                fi += 1
                if fi < fend:
                    fnow = p[fi]
            if hh != 0.0:
                p[hi] = hh
                hi += 1
    while ei < eend:
        q, hh = _two_sum(q, enow)
        ei += 1
        if ei < eend:
            enow = p[ei]
        if hh != 0.0:
            p[hi] = hh
            hi += 1
    while fi < fend:
        q, hh = _two_sum(q, fnow)
        fi += 1
        if fi < fend:
            fnow = p[fi]
        if hh != 0.0:
            p[hi] = hh
            hi += 1
    if q != 0.0 or hi == ho:
        p[hi] = q
        hi += 1
    return hi - ho


@njit(cache=True, nogil=True)
def _scale(p, eo, elen, b, ho):
    """scale_expansion_zeroelim: p[ho:] = e * b; returns the length."""
    q, hh = _two_product(p[eo], b)
    hi = ho
    if hh != 0.0:
        p[hi] = hh
        hi += 1
    for i in range(eo + 1, eo + elen):
        p1, p0 = _two_product(p[i], b)
        s, hh = _two_sum(q, p0)
        if hh != 0.0:
            p[hi] = hh
            hi += 1
        q, hh = _fast_two_sum(p1, s)
        if hh != 0.0:
            p[hi] = hh
            hi += 1
    if q != 0.0 or hi == ho:
        p[hi] = q
        hi += 1
    return hi - ho


@njit(cache=True, nogil=True)
def _compress(p, eo, elen):
    """Shewchuk's compress, in place; returns the new length."""
    if elen <= 1:
        return elen
    bottom = eo + elen - 1
    q = p[bottom]
    for i in range(eo + elen - 2, eo - 1, -1):
        qnew, small = _fast_two_sum(q, p[i])
        if small != 0.0:
            p[bottom] = qnew
            bottom -= 1
            q = small
        else:
            q = qnew
    top = eo
    for i in range(bottom + 1, eo + elen):
        qnew, small = _fast_two_sum(p[i], q)
        if small != 0.0:
            p[top] = small
            top += 1
        q = qnew
    p[top] = q
    return top + 1 - eo


@njit(cache=True, nogil=True)
def _mul(p, eo, elen, fo, flen, oo, so, ao):
    """p[oo:] = e * f, compressed; returns the length.

    ``so`` and ``ao`` are scratch offsets. Room needed: ``2*max(elen, flen)``
    at ``so``, ``2*elen*flen`` at ``ao`` and at ``oo``.
    """
    if flen > elen:
        eo, elen, fo, flen = fo, flen, eo, elen
    if flen == 1:
        b = p[fo]
        if b == 0.0 or (elen == 1 and p[eo] == 0.0):
            p[oo] = 0.0
            return 1
        if elen == 1:
            x, y = _two_product(p[eo], b)
            if y != 0.0:
                p[oo] = y
                p[oo + 1] = x
                return 2
            p[oo] = x
            return 1
        return _compress(p, oo, _scale(p, eo, elen, b, oo))
    n = _scale(p, eo, elen, p[fo], oo)
    cur = oo
    other = ao
    for j in range(fo + 1, fo + flen):
        ns = _scale(p, eo, elen, p[j], so)
        n = _sum(p, cur, n, so, ns, other)
        cur, other = other, cur
    if cur != oo:
        _copy(p, cur, n, oo)
    return _compress(p, oo, n)


@njit(cache=True, nogil=True)
def _negate(p, eo, elen):
    for i in range(eo, eo + elen):
        p[i] = -p[i]


@njit(cache=True, nogil=True)
def _sign_of(p, eo, elen):
    top = p[eo + elen - 1]
    return 1 if top > 0.0 else (-1 if top < 0.0 else 0)


# ---------------------------------------------------------------------------
# Exponent bounds, and the rescaling that keeps expansion arithmetic exact
#
# A node of the evaluation tree carries (L, H): its components (and the
# partial sums formed while computing it) are integer multiples of 2**L and
# smaller than 2**H in magnitude. A zero node is (_BIG, -_BIG). A node of
# degree n, after scaling every coordinate by 2**s, is exact when
# L + n*s >= -1074 (no bit falls below the subnormal grid) and
# H + n*s <= 1020 (no overflow, with margin). Products add bounds (H + 2),
# sums take min L and max H (+ 1).

_BIG = 1 << 20


@njit(cache=True, nogil=True)
def _lowbit_exponent(x):
    """Exponent of the lowest set bit of the non-zero float ``x``."""
    m, e = math.frexp(x)
    mi = np.int64(m * 9007199254740992.0)  # exact: 53-bit integer mantissa
    if mi < 0:
        mi = -mi
    t = e - 53
    while (mi & 1) == 0:
        mi >>= 1
        t += 1
    return t


@njit(cache=True, nogil=True)
def _magnitudes(xs, lo, hi):
    """(all zero, every non-zero ``|x|`` in ``[lo, hi)``, some ``|x| >= 2**1022``)."""
    zero = True
    inside = True
    huge = False
    for x in xs:
        if x != 0.0:
            zero = False
            a = abs(x)
            if a < lo or a >= hi:
                inside = False
            if a >= 4.49423283715579e307:  # 2**1022
                huge = True
    return zero, inside, huge


@njit(cache=True, nogil=True)
def _quarter_exactly(xs):
    """True when every entry of ``xs`` times 1/4 is exact (no bit below 2**-1074)."""
    for x in xs:
        if x != 0.0 and _lowbit_exponent(x) < -1072:
            return False
    return True


@njit(cache=True, nogil=True)
def _finite(xs):
    for x in xs:
        if not math.isfinite(x):
            return False
    return True


@njit(cache=True, nogil=True)
def _bounds(p, eo, n):
    """(L, H) of an expansion (a coordinate difference)."""
    if n == 1 and p[eo] == 0.0:
        return _BIG, -_BIG
    lo = _BIG
    for i in range(eo, eo + n):
        if p[i] != 0.0:
            lo = min(lo, _lowbit_exponent(p[i]))
    return lo, math.frexp(p[eo + n - 1])[1]


@njit(cache=True, nogil=True)
def _pbound(u, v):
    """(L, H) of a product."""
    if u[0] == _BIG or v[0] == _BIG:
        return _BIG, -_BIG
    return u[0] + v[0], u[1] + v[1] + 2


@njit(cache=True, nogil=True)
def _sbound(u, v):
    """(L, H) of a sum."""
    if u[0] == _BIG:
        return v
    if v[0] == _BIG:
        return u
    return min(u[0], v[0]), max(u[1], v[1]) + 1


@njit(cache=True, nogil=True)
def _window(node, n, window):
    """Narrow the feasible shifts ``window = (lo, hi)`` by a node of degree n."""
    if node[0] == _BIG:
        return window
    return max(window[0], -((1074 + node[0]) // n)), min(window[1], (1020 - node[1]) // n)


@njit(cache=True, nogil=True)
def _window_sum(u, v, n, window):
    """Windows of the two products ``u``, ``v`` and of their sum; returns (sum, window)."""
    window = _window(u, n, window)
    window = _window(v, n, window)
    total = _sbound(u, v)
    return total, _window(total, n, window)


@njit(cache=True, nogil=True)
def _pick_shift(window):
    """The feasible shift nearest to 0, or _NO_SHIFT."""
    lo, hi = window
    if lo > hi:
        return _NO_SHIFT
    if lo > 0:
        return lo
    if hi < 0:
        return hi
    return 0


@njit(cache=True, nogil=True)
def _ldexp_expansion(p, eo, n, s):
    for i in range(eo, eo + n):
        p[i] = math.ldexp(p[i], s)


# ---------------------------------------------------------------------------
# orient2d


@njit(cache=True, nogil=True)
def _in_range(d, lo, hi):
    a = abs(d)
    return d == 0.0 or (a >= lo and a <= hi)


# When every coordinate of a point set is 0 or has magnitude in [2**-197,
# 2**248], every coordinate difference is 0 or within [2**-249, 2**249]: at
# most 2**249, and, when not 0, a multiple of the smaller operand's unit in
# the last place, at least 2**-249 (rounding keeps it there). That is inside
# both filters' guards, so the ``*_plain`` kernels skip them: the same
# verdicts, fewer instructions.
_PLAIN_LO = 2.0**-197
_PLAIN_HI = 2.0**248


@njit(cache=True, nogil=True)
def plain_range(xy):
    """Are all coordinates of ``xy`` (float64, (n, 2)) 0 or of magnitude within [2**-197, 2**248]?"""
    for i in range(xy.shape[0]):
        for j in range(2):
            a = abs(xy[i, j])
            if a != 0.0 and not (_PLAIN_LO <= a <= _PLAIN_HI):  # (false for NaN)
                return False
    return True


@njit(cache=True, nogil=True, inline="always")
def _orient2d_plain(ax, ay, bx, by, cx, cy):
    """The float filter of :func:`_orient2d_filter` without its range guard."""
    acx = ax - cx
    acy = ay - cy
    bcx = bx - cx
    bcy = by - cy
    detleft = acx * bcy
    detright = acy * bcx
    det = detleft - detright
    if abs(det) > _CCW_ERRBOUND_A * (abs(detleft) + abs(detright)):
        return 1 if det > 0.0 else -1
    if detleft == 0.0 and detright == 0.0:
        return 0
    return _FILTER_FAIL


@njit(cache=True, nogil=True)
def _orient2d_filter(ax, ay, bx, by, cx, cy):
    lo = _ORIENT_LO
    hi = _ORIENT_HI
    if (
        _in_range(ax - cx, lo, hi)
        and _in_range(ay - cy, lo, hi)
        and _in_range(bx - cx, lo, hi)
        and _in_range(by - cy, lo, hi)
    ):
        return _orient2d_plain(ax, ay, bx, by, cx, cy)
    return _FILTER_FAIL


@njit(cache=True, nogil=True)
def _orient2d_slow(ax, ay, bx, by, cx, cy, p):
    xs = (ax, ay, bx, by, cx, cy)
    if not _finite(xs):
        return UNDECIDED
    # quick: every non-zero |x| in [2**(T_MIN + 52), 2**E_MAX), so the lowest
    # bit of every coordinate is >= 2**T_MIN and no rescaling is needed.
    zero, quick, huge = _magnitudes(xs, _ORIENT_QUICK_LO, _ORIENT_QUICK_HI)
    if zero:
        return 0
    if huge:  # the differences could overflow: quarter everything first
        if not _quarter_exactly(xs):
            return UNDECIDED
        ax *= 0.25
        ay *= 0.25
        bx *= 0.25
        by *= 0.25
        cx *= 0.25
        cy *= 0.25
    # Offsets (int64 variables, so that no helper is specialised per literal):
    # differences at 0..7, products at 8 and 16, scratch at 24 and 28,
    # determinant at 36.
    zero = np.int64(0)
    o_acx = zero
    o_acy = zero + 2
    o_bcx = zero + 4
    o_bcy = zero + 6
    nacx = _diff_expansion(ax, cx, p, o_acx)
    nacy = _diff_expansion(ay, cy, p, o_acy)
    nbcx = _diff_expansion(bx, cx, p, o_bcx)
    nbcy = _diff_expansion(by, cy, p, o_bcy)
    if not quick:
        b_acx = _bounds(p, o_acx, nacx)
        b_acy = _bounds(p, o_acy, nacy)
        b_bcx = _bounds(p, o_bcx, nbcx)
        b_bcy = _bounds(p, o_bcy, nbcy)
        one = zero + 1
        window = (-_BIG, _BIG)
        window = _window(b_acx, one, window)
        window = _window(b_acy, one, window)
        window = _window(b_bcx, one, window)
        window = _window(b_bcy, one, window)
        _, window = _window_sum(_pbound(b_acx, b_bcy), _pbound(b_acy, b_bcx), one + 1, window)
        s = _pick_shift(window)
        if s == _NO_SHIFT:
            return UNDECIDED
        if s != 0:
            _ldexp_expansion(p, o_acx, nacx, s)
            _ldexp_expansion(p, o_acy, nacy, s)
            _ldexp_expansion(p, o_bcx, nbcx, s)
            _ldexp_expansion(p, o_bcy, nbcy, s)
    o_p = zero + 8
    o_q = zero + 16
    o_scl = zero + 24
    o_acc = zero + 28
    o_det = zero + 36
    np_ = _mul(p, o_acx, nacx, o_bcy, nbcy, o_p, o_scl, o_acc)
    nq = _mul(p, o_acy, nacy, o_bcx, nbcx, o_q, o_scl, o_acc)
    _negate(p, o_q, nq)
    n = _sum(p, o_p, np_, o_q, nq, o_det)
    return _sign_of(p, o_det, n)


@njit(cache=True, nogil=True)
def orient2d_nb_ws(ax, ay, bx, by, cx, cy, work):
    """:func:`orient2d_nb` using the caller's scratch ``work``.

    ``work`` is a C-contiguous float64 array of length >= 52 (any
    :func:`workspace` will do; a shorter one raises ``ValueError`` when the
    exact stage needs it); reuse it across calls to avoid allocation.
    """
    r = _orient2d_filter(ax, ay, bx, by, cx, cy)
    if r != _FILTER_FAIL:
        return r
    if work.shape[0] < 52:
        raise ValueError("orient2d_nb_ws: workspace too short")
    return _orient2d_slow(ax, ay, bx, by, cx, cy, _data_ptr(work))


@njit(cache=True, nogil=True, inline="always")
def orient2d_nb_plain_ws(ax, ay, bx, by, cx, cy, work):
    """:func:`orient2d_nb_ws` for coordinates within :func:`plain_range` (no range guard, same result)."""
    r = _orient2d_plain(ax, ay, bx, by, cx, cy)
    if r != _FILTER_FAIL:
        return r
    if work.shape[0] < 52:
        raise ValueError("orient2d_nb_plain_ws: workspace too short")
    return _orient2d_slow(ax, ay, bx, by, cx, cy, _data_ptr(work))


@njit(cache=True, nogil=True)
def orient2d_nb(ax, ay, bx, by, cx, cy):
    """Exact orientation of ``(a, b, c)``: +1 ccw, -1 cw, 0 collinear.

    Returns ``UNDECIDED`` (2) only in the cases listed in the module docstring.
    Allocates a small scratch array when the float filter fails.
    """
    r = _orient2d_filter(ax, ay, bx, by, cx, cy)
    if r != _FILTER_FAIL:
        return r
    work = np.empty(64)
    return _orient2d_slow(ax, ay, bx, by, cx, cy, _data_ptr(work))


# ---------------------------------------------------------------------------
# incircle


@njit(cache=True, nogil=True, inline="always")
def _incircle_plain(ax, ay, bx, by, cx, cy, dx, dy):
    """The float filter of :func:`_incircle_filter` without its range guard."""
    adx = ax - dx
    ady = ay - dy
    bdx = bx - dx
    bdy = by - dy
    cdx = cx - dx
    cdy = cy - dy
    bdxcdy = bdx * cdy
    cdxbdy = cdx * bdy
    cdxady = cdx * ady
    adxcdy = adx * cdy
    adxbdy = adx * bdy
    bdxady = bdx * ady
    alift = adx * adx + ady * ady
    blift = bdx * bdx + bdy * bdy
    clift = cdx * cdx + cdy * cdy
    det = alift * (bdxcdy - cdxbdy) + blift * (cdxady - adxcdy) + clift * (adxbdy - bdxady)
    permanent = (
        (abs(bdxcdy) + abs(cdxbdy)) * alift + (abs(cdxady) + abs(adxcdy)) * blift + (abs(adxbdy) + abs(bdxady)) * clift
    )
    if abs(det) > _ICC_ERRBOUND_A * permanent:
        return 1 if det > 0.0 else -1
    return _FILTER_FAIL


@njit(cache=True, nogil=True)
def _incircle_filter(ax, ay, bx, by, cx, cy, dx, dy):
    lo = _INCIRCLE_LO
    hi = _INCIRCLE_HI
    if (
        _in_range(ax - dx, lo, hi)
        and _in_range(ay - dy, lo, hi)
        and _in_range(bx - dx, lo, hi)
        and _in_range(by - dy, lo, hi)
        and _in_range(cx - dx, lo, hi)
        and _in_range(cy - dy, lo, hi)
    ):
        return _incircle_plain(ax, ay, bx, by, cx, cy, dx, dy)
    return _FILTER_FAIL


@njit(cache=True, nogil=True)
def _lift(p, xo, nx, yo, ny, oo, base):
    """p[oo:] = x*x + y*y, compressed; returns the length."""
    o_p = base + _W_P
    o_q = base + _W_Q
    o_scl = base + _W_SCL
    o_acc = base + _W_ACC
    np_ = _mul(p, xo, nx, xo, nx, o_p, o_scl, o_acc)
    nq = _mul(p, yo, ny, yo, ny, o_q, o_scl, o_acc)
    return _compress(p, oo, _sum(p, o_p, np_, o_q, nq, oo))


@njit(cache=True, nogil=True)
def _cross(p, uxo, nux, vyo, nvy, vxo, nvx, uyo, nuy, oo, base):
    """p[oo:] = ux*vy - vx*uy, compressed; returns the length."""
    o_p = base + _W_P
    o_q = base + _W_Q
    o_scl = base + _W_SCL
    o_acc = base + _W_ACC
    np_ = _mul(p, uxo, nux, vyo, nvy, o_p, o_scl, o_acc)
    nq = _mul(p, vxo, nvx, uyo, nuy, o_q, o_scl, o_acc)
    _negate(p, o_q, nq)
    return _compress(p, oo, _sum(p, o_p, np_, o_q, nq, oo))


@njit(cache=True, nogil=True)
def _incircle_shift(p, nadx, nady, nbdx, nbdy, ncdx, ncdy, base):
    """Shift making the whole incircle evaluation tree exact, or _NO_SHIFT."""
    adx = _bounds(p, base + _W_ADX, nadx)
    ady = _bounds(p, base + _W_ADY, nady)
    bdx = _bounds(p, base + _W_BDX, nbdx)
    bdy = _bounds(p, base + _W_BDY, nbdy)
    cdx = _bounds(p, base + _W_CDX, ncdx)
    cdy = _bounds(p, base + _W_CDY, ncdy)
    one = base - base + 1
    two = one + 1
    four = two + two
    window = (-_BIG, _BIG)
    for d in (adx, ady, bdx, bdy, cdx, cdy):
        window = _window(d, one, window)
    alift, window = _window_sum(_pbound(adx, adx), _pbound(ady, ady), two, window)
    blift, window = _window_sum(_pbound(bdx, bdx), _pbound(bdy, bdy), two, window)
    clift, window = _window_sum(_pbound(cdx, cdx), _pbound(cdy, cdy), two, window)
    bc, window = _window_sum(_pbound(bdx, cdy), _pbound(cdx, bdy), two, window)
    ca, window = _window_sum(_pbound(cdx, ady), _pbound(adx, cdy), two, window)
    ab, window = _window_sum(_pbound(adx, bdy), _pbound(bdx, ady), two, window)
    m1 = _pbound(alift, bc)
    m2 = _pbound(blift, ca)
    m3 = _pbound(clift, ab)
    s1, window = _window_sum(m1, m2, four, window)
    _, window = _window_sum(s1, m3, four, window)
    return _pick_shift(window)


@njit(cache=True, nogil=True)
def _incircle_slow(ax, ay, bx, by, cx, cy, dx, dy, p):
    xs = (ax, ay, bx, by, cx, cy, dx, dy)
    if not _finite(xs):
        return UNDECIDED
    # quick: every non-zero |x| in [2**(T_MIN + 52), 2**E_MAX), so the lowest
    # bit of every coordinate is >= 2**T_MIN and no rescaling is needed.
    zero, quick, huge = _magnitudes(xs, _INCIRCLE_QUICK_LO, _INCIRCLE_QUICK_HI)
    if zero:
        return 0
    if huge:  # the differences could overflow: quarter everything first
        if not _quarter_exactly(xs):
            return UNDECIDED
        ax *= 0.25
        ay *= 0.25
        bx *= 0.25
        by *= 0.25
        cx *= 0.25
        cy *= 0.25
        dx *= 0.25
        dy *= 0.25
    base = np.int64(0)  # offsets as int64 variables: no per-literal specialisation
    o_adx = base + _W_ADX
    o_ady = base + _W_ADY
    o_bdx = base + _W_BDX
    o_bdy = base + _W_BDY
    o_cdx = base + _W_CDX
    o_cdy = base + _W_CDY
    nadx = _diff_expansion(ax, dx, p, o_adx)
    nady = _diff_expansion(ay, dy, p, o_ady)
    nbdx = _diff_expansion(bx, dx, p, o_bdx)
    nbdy = _diff_expansion(by, dy, p, o_bdy)
    ncdx = _diff_expansion(cx, dx, p, o_cdx)
    ncdy = _diff_expansion(cy, dy, p, o_cdy)
    if not quick:
        s = _incircle_shift(p, nadx, nady, nbdx, nbdy, ncdx, ncdy, base)
        if s == _NO_SHIFT:
            return UNDECIDED
        if s != 0:
            _ldexp_expansion(p, o_adx, nadx, s)
            _ldexp_expansion(p, o_ady, nady, s)
            _ldexp_expansion(p, o_bdx, nbdx, s)
            _ldexp_expansion(p, o_bdy, nbdy, s)
            _ldexp_expansion(p, o_cdx, ncdx, s)
            _ldexp_expansion(p, o_cdy, ncdy, s)
    o_alift = base + _W_ALIFT
    o_blift = base + _W_BLIFT
    o_clift = base + _W_CLIFT
    o_bc = base + _W_BC
    o_ca = base + _W_CA
    o_ab = base + _W_AB
    nal = _lift(p, o_adx, nadx, o_ady, nady, o_alift, base)
    nbl = _lift(p, o_bdx, nbdx, o_bdy, nbdy, o_blift, base)
    ncl = _lift(p, o_cdx, ncdx, o_cdy, ncdy, o_clift, base)
    nbc = _cross(p, o_bdx, nbdx, o_cdy, ncdy, o_cdx, ncdx, o_bdy, nbdy, o_bc, base)
    nca = _cross(p, o_cdx, ncdx, o_ady, nady, o_adx, nadx, o_cdy, ncdy, o_ca, base)
    nab = _cross(p, o_adx, nadx, o_bdy, nbdy, o_bdx, nbdx, o_ady, nady, o_ab, base)
    o_scl = base + _W_SCL
    o_acc = base + _W_ACC
    o_m1 = base + _W_M1
    o_m2 = base + _W_M2
    o_s1 = base + _W_S1
    o_s2 = base + _W_S2
    n1 = _mul(p, o_alift, nal, o_bc, nbc, o_m1, o_scl, o_acc)
    n2 = _mul(p, o_blift, nbl, o_ca, nca, o_m2, o_scl, o_acc)
    ns1 = _sum(p, o_m1, n1, o_m2, n2, o_s1)
    n3 = _mul(p, o_clift, ncl, o_ab, nab, o_m1, o_scl, o_acc)
    ns2 = _sum(p, o_s1, ns1, o_m1, n3, o_s2)
    return _sign_of(p, o_s2, ns2)


@njit(cache=True, nogil=True)
def incircle_nb_ws(ax, ay, bx, by, cx, cy, dx, dy, work):
    """:func:`incircle_nb` using the caller's scratch ``work``.

    ``work`` is a C-contiguous float64 array of length >= ``WORKSPACE_SIZE``
    (see :func:`workspace`; a shorter one raises ``ValueError`` when the exact
    stage needs it); reuse it across calls to avoid allocation.
    """
    r = _incircle_filter(ax, ay, bx, by, cx, cy, dx, dy)
    if r != _FILTER_FAIL:
        return r
    if work.shape[0] < WORKSPACE_SIZE:
        raise ValueError("incircle_nb_ws: workspace shorter than WORKSPACE_SIZE")
    return _incircle_slow(ax, ay, bx, by, cx, cy, dx, dy, _data_ptr(work))


@njit(cache=True, nogil=True, inline="always")
def incircle_nb_plain_ws(ax, ay, bx, by, cx, cy, dx, dy, work):
    """:func:`incircle_nb_ws` for coordinates within :func:`plain_range` (no range guard, same result)."""
    r = _incircle_plain(ax, ay, bx, by, cx, cy, dx, dy)
    if r != _FILTER_FAIL:
        return r
    if work.shape[0] < WORKSPACE_SIZE:
        raise ValueError("incircle_nb_plain_ws: workspace shorter than WORKSPACE_SIZE")
    return _incircle_slow(ax, ay, bx, by, cx, cy, dx, dy, _data_ptr(work))


@njit(cache=True, nogil=True)
def incircle_nb(ax, ay, bx, by, cx, cy, dx, dy):
    """Exact in-circle test: +1 inside, 0 cocircular, -1 outside (ccw a, b, c).

    Returns ``UNDECIDED`` (2) only in the cases listed in the module docstring.
    Allocates a scratch array of ``WORKSPACE_SIZE`` floats when the float
    filter fails; use :func:`incircle_nb_ws` in hot loops.
    """
    r = _incircle_filter(ax, ay, bx, by, cx, cy, dx, dy)
    if r != _FILTER_FAIL:
        return r
    work = np.empty(WORKSPACE_SIZE)
    return _incircle_slow(ax, ay, bx, by, cx, cy, dx, dy, _data_ptr(work))


@njit(cache=True, nogil=True)
def workspace():
    """A fresh scratch array for :func:`orient2d_nb_ws` / :func:`incircle_nb_ws`."""
    return np.empty(WORKSPACE_SIZE)


# ---------------------------------------------------------------------------
# Array wrappers


@njit(cache=True, nogil=True)
def _orient2d_rows(a, b, c, out):
    """Kernel results per row into ``out`` (may hold UNDECIDED); returns their count."""
    w = np.empty(64)
    undecided = 0
    for i in range(a.shape[0]):
        r = orient2d_nb_ws(a[i, 0], a[i, 1], b[i, 0], b[i, 1], c[i, 0], c[i, 1], w)
        out[i] = r
        if r == UNDECIDED:
            undecided += 1
    return undecided


@njit(cache=True, nogil=True)
def _incircle_rows(a, b, c, d, out):
    """Kernel results per row into ``out`` (may hold UNDECIDED); returns their count."""
    w = np.empty(WORKSPACE_SIZE)
    undecided = 0
    for i in range(a.shape[0]):
        r = incircle_nb_ws(a[i, 0], a[i, 1], b[i, 0], b[i, 1], c[i, 0], c[i, 1], d[i, 0], d[i, 1], w)
        out[i] = r
        if r == UNDECIDED:
            undecided += 1
    return undecided


def _as_rows(*pts):
    arrays = [np.ascontiguousarray(p, dtype=np.float64) for p in pts]
    shape = arrays[0].shape
    if len(shape) != 2 or shape[1] != 2 or any(p.shape != shape for p in arrays):
        raise ValueError("points must be float64 arrays of one shape (k, 2)")
    return arrays


def _resolve(out, pts, exact):
    rows = np.flatnonzero(out == UNDECIDED)
    sub = [p[rows] for p in pts]
    if not all(np.isfinite(p).all() for p in sub):
        raise ValueError("coordinates must be finite")
    out[rows] = exact(*sub)


def orient2d_batch(a: np.ndarray, b: np.ndarray, c: np.ndarray) -> np.ndarray:
    """Exact :func:`delcheck.predicates.orient2d` of rows, through the kernels.

    Parameters
    ----------
    a, b, c : ndarray of float64, shape (k, 2)

    Returns
    -------
    ndarray of int8, shape (k,)
        +1 ccw, -1 cw, 0 collinear. Rows the kernel leaves ``UNDECIDED`` are
        evaluated by :func:`delcheck.predicates.orient2d_exact`.

    Raises
    ------
    ValueError
        If shapes differ or are not (k, 2), or a coordinate is not finite.

    >>> import numpy as np
    >>> orient2d_batch(np.zeros((2, 2)), np.array([[1.0, 1.0]] * 2), np.array([[2.0, 2.0], [0.0, 1.0]]))
    array([0, 1], dtype=int8)
    """
    pts = _as_rows(a, b, c)
    out = np.empty(pts[0].shape[0], dtype=np.int8)
    if _orient2d_rows(pts[0], pts[1], pts[2], out):
        _resolve(out, pts, _predicates.orient2d_exact)
    return out


def incircle_batch(a: np.ndarray, b: np.ndarray, c: np.ndarray, d: np.ndarray) -> np.ndarray:
    """Exact :func:`delcheck.predicates.incircle` of rows, through the kernels.

    Parameters
    ----------
    a, b, c, d : ndarray of float64, shape (k, 2)

    Returns
    -------
    ndarray of int8, shape (k,)
        +1 inside, 0 cocircular, -1 outside (for ccw ``a, b, c``). Rows the
        kernel leaves ``UNDECIDED`` are evaluated by
        :func:`delcheck.predicates.incircle_exact`.

    Raises
    ------
    ValueError
        If shapes differ or are not (k, 2), or a coordinate is not finite.

    >>> import numpy as np
    >>> sq = np.array([[0.0, 0.0], [0.1, 0.0], [0.1, 0.3], [0.0, 0.3]])
    >>> incircle_batch(*sq[:, None, :])
    array([0], dtype=int8)
    """
    pts = _as_rows(a, b, c, d)
    out = np.empty(pts[0].shape[0], dtype=np.int8)
    if _incircle_rows(pts[0], pts[1], pts[2], pts[3], out):
        _resolve(out, pts, _predicates.incircle_exact)
    return out


def _benchmark(n: int = 2_000_000, repeat: int = 3, seed: int = 1) -> None:
    """Print the throughput of :func:`incircle_batch` against
    :func:`delcheck.predicates.incircle` on ``n`` all-cocircular grid quads.

    Each quad is an axis-aligned rectangle of grid points (cocircular, so the
    float filter fails on every row). Not a test; run with
    ``python -c "from delcheck._kernels import _benchmark; _benchmark()"``.
    """
    import time

    rng = np.random.default_rng(seed)
    for name, step in (("i/10", 0.1), ("i*0.001", 0.001), ("integers", 1.0)):
        i0 = rng.integers(0, 1000, n)
        j0 = rng.integers(0, 1000, n)
        i1 = i0 + rng.integers(1, 20, n)
        j1 = j0 + rng.integers(1, 20, n)
        if step == 0.1:
            x0, x1, y0, y1 = i0 / 10.0, i1 / 10.0, j0 / 10.0, j1 / 10.0
        else:
            x0, x1, y0, y1 = i0 * step, i1 * step, j0 * step, j1 * step
        quads = [np.column_stack(v) for v in ((x0, y0), (x1, y0), (x1, y1), (x0, y1))]
        incircle_batch(*(q[:10] for q in quads))  # compile or load from cache
        best = np.inf
        for _ in range(repeat):
            t = time.perf_counter()
            got = incircle_batch(*quads)
            best = min(best, time.perf_counter() - t)
        t = time.perf_counter()
        ref = _predicates.incircle(*quads)
        t_ref = time.perf_counter() - t
        assert np.array_equal(got, ref) and not got.any()
        print(
            f"{name:9s} n={n}: incircle_batch {best:.3f} s ({best / n * 1e9:.0f} ns/quad), "
            f"predicates.incircle {t_ref:.3f} s ({t_ref / n * 1e9:.0f} ns/quad, "
            f"{_predicates.filter_stats['incircle_exact']} exact rows), speed-up {t_ref / best:.1f}x"
        )
