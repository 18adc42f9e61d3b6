"""Compiled kernels for checking large meshes: one pass per step, no temporaries.

The numpy paths in :mod:`delcheck.mesh`, :mod:`delcheck.validity` and
:mod:`delcheck.star` are the reference; these kernels compute the same arrays
in O(m) compiled loops, for meshes large enough that numpy's sorting and
temporaries dominate (see :mod:`delcheck._dispatch`). Each predicate call goes
through the exact kernels of :mod:`delcheck._kernels`; a call they cannot
decide (coordinates spanning extreme exponent ranges) is marked
``UNDECIDED`` here and settled by the caller with the Python-integer path.

Before them, :func:`scan_arrays` copies the triangles and flags, in one
pass, what the validation's cheap numpy tests would find (non-finite
coordinates, indices out of range, repeated indices), so those tests run
only to explain a flag.

Every step of the check (orientation, pairing, in-circle signs) is a call
of one compiled entry point, :func:`_check_part`, split into parts run on
as many threads (the kernels release the GIL), each part taking a slice of
the triangles and their half-edges. The arrays are the same whatever the
split. Vertex ids in random order make these loops wait on memory; they ask
for the reads they will make a few dozen iterations ahead (a prefetch hint,
no effect on results).

numba is imported only when this module is, so small meshes and ``--help``
never pay for it.
"""

from __future__ import annotations

import math
import os
import threading

import numpy as np
from numba import njit

from ._kernels import (
    _prefetch,
    _PLAIN_HI,
    _PLAIN_LO,
    UNDECIDED,
    incircle_nb_plain_ws,
    incircle_nb_ws,
    orient2d_nb_plain_ws,
    orient2d_nb_ws,
    plain_range,
    workspace,
)

__all__ = ["scan_arrays", "check_arrays", "pair_halfedges_fast", "orient_triangles_fast", "incircle_halfedges_fast",
           "not_strictly_inside_fast", "UNDECIDED", "NONFINITE", "OUT_OF_RANGE", "REPEATED",
           "PLAIN"]

# Flags of :func:`scan_arrays`: what the numpy passes of the validation must
# explain, and PLAIN for :func:`check_arrays`.
NONFINITE = 1
OUT_OF_RANGE = 2
REPEATED = 4
PLAIN = 8


# A vertex with more incident edges than this sends pairing to the numpy path
# (the per-vertex matching below is quadratic in the vertex degree).
_MAX_BUCKET = 256
# A bucket word packs (larger vertex id << 33) | (direction << 32) | half-edge id in an int64.
_LOW32 = (1 << 32) - 1
_MAX_PACKED_VERTEX = (1 << 30) - 1
_MAX_PACKED_HALFEDGE = _LOW32

# The steps of the check, each one call of :func:`_check_part` (one dispatcher
# for all of them: numba loads each cached dispatcher separately, 0.04-0.08 s
# each). Pairing is a counting sort of the half-edges on their smaller
# endpoint (_COUNT, _OFFSETS, _SCATTER) and a scan of each vertex's bucket (_MATCH).
_ORIENT = 0
_COUNT = 1
_ORIENT_COUNT = 2
_OFFSETS = 3
_SCATTER = 4
_MATCH = 5
_INCIRCLE = 6

# How many triangles or half-edges ahead the loops ask for the random reads
# they will make (vertex ids in random order make every step wait on memory).
_AHEAD = 32

@njit(cache=True, nogil=True)
def _orient_range(points, triangles, out, t0, t1, plain):
    """orient2d of triangles t0..t1-1; 1 if one is not strictly counter-clockwise (or undecided), else 0.

    ``plain``: every coordinate is within :func:`delcheck._kernels.plain_range`.
    """
    w = workspace()
    status = 0
    for t in range(t0, t1):
        u = t + _AHEAD
        if u < t1:
            _prefetch(points, triangles[u, 0])
            _prefetch(points, triangles[u, 1])
            _prefetch(points, triangles[u, 2])
        a, b, c = triangles[t, 0], triangles[t, 1], triangles[t, 2]
        ax, ay, bx, by, cx, cy = points[a, 0], points[a, 1], points[b, 0], points[b, 1], points[c, 0], points[c, 1]
        if plain:
            r = orient2d_nb_plain_ws(ax, ay, bx, by, cx, cy, w)
        else:
            r = orient2d_nb_ws(ax, ay, bx, by, cx, cy, w)
        out[t] = r
        if r != 1:
            status = 1
    return status


@njit(cache=True, nogil=True)
def _count_range(flat, counts, e0, e1):
    """counts[v] = how many half-edges e0..e1-1 have v as their smaller endpoint."""
    counts[:] = 0
    for e in range(e0, e1):
        f = e + 2 * _AHEAD
        if f < e1:
            _prefetch(counts, min(flat[f], flat[f - 2 if f % 3 == 2 else f + 1]))
        en = e - 2 if e % 3 == 2 else e + 1
        counts[min(flat[e], flat[en])] += 1


@njit(cache=True, nogil=True)
def _offsets(counts):
    """Per-part counts (parts, n) to per-part write positions, in place; 2 if a vertex is too busy.

    Vertex v's bucket holds part 0's half-edges, then part 1's, ... After
    the scatter, the last part's row holds each bucket's end.
    """
    parts, n = counts.shape
    run = 0
    for v in range(n):
        size = 0
        for k in range(parts):
            size += counts[k, v]
        if size > _MAX_BUCKET:
            return 2
        for k in range(parts):
            c = counts[k, v]
            counts[k, v] = run
            run += c
    return 0


@njit(cache=True, nogil=True)
def _scatter_range(flat, cursor, bucket, e0, e1):
    """Half-edges e0..e1-1 into their buckets, one packed word each: (larger endpoint, direction, id)."""
    for e in range(e0, e1):
        # The cursor two steps ahead, then the bucket slot it points at (exact
        # unless the vertex recurs in between: then a slot or so off).
        f = e + 2 * _AHEAD
        if f < e1:
            _prefetch(cursor, min(flat[f], flat[f - 2 if f % 3 == 2 else f + 1]))
        f = e + _AHEAD
        if f < e1:
            _prefetch(bucket, cursor[min(flat[f], flat[f - 2 if f % 3 == 2 else f + 1])])
        en = e - 2 if e % 3 == 2 else e + 1
        a, b = flat[e], flat[en]
        lo = min(a, b)
        bucket[cursor[lo]] = (max(a, b) << 33) | (np.int64(a < b) << 32) | e
        cursor[lo] += 1


@njit(cache=True, nogil=True)
def _match_range(ends, bucket, halfedges, v0, v1):
    """Twins within the buckets of vertices v0..v1-1 (each read sequentially).

    Writes ``halfedges`` of every half-edge in these buckets (-1 when it has
    no twin). Returns 0, or 1 when an edge is used three times or twice in
    one direction (then some entries are left unwritten).
    """
    for v in range(v0, v1):
        end = ends[v]
        for p in range(ends[v - 1] if v > 0 else 0, end):
            word = bucket[p]
            if word < 0:
                continue  # already paired
            hi = word >> 33
            mate = -1
            for q in range(p + 1, end):
                other = bucket[q]
                if other >> 33 == hi:  # (a paired word, -1, gives -1: one branch, not two)
                    if mate != -1 or ((other ^ word) >> 32) & 1 == 0:  # a third use, or the same direction
                        return 1
                    mate = q
            if mate != -1:
                e, f = word & _LOW32, bucket[mate] & _LOW32
                halfedges[e] = f
                halfedges[f] = e
                bucket[mate] = -1
            else:
                halfedges[word & _LOW32] = -1  # every half-edge is written once (no fill before)
    return 0


@njit(cache=True, nogil=True)
def _incircle_range(points, flat, halfedges, out, e0, e1, plain):
    w = workspace()
    for e in range(e0, e1):
        # The twin's far vertex two steps ahead, its point and this triangle's one step ahead.
        f = e + 4 * _AHEAD
        if f < e1:
            twin = halfedges[f]
            if twin > f:
                _prefetch(flat, twin + 2 if twin % 3 == 0 else twin - 1)
        f = e + 2 * _AHEAD
        if f < e1:
            twin = halfedges[f]
            if twin > f:
                _prefetch(points, flat[twin + 2 if twin % 3 == 0 else twin - 1])
            _prefetch(points, flat[f])
        twin = halfedges[e]
        if twin <= e:
            out[e] = -1
            continue
        en = e - 2 if e % 3 == 2 else e + 1
        ep = e + 2 if e % 3 == 0 else e - 1
        tp = twin + 2 if twin % 3 == 0 else twin - 1
        a, b, c, d = flat[e], flat[en], flat[ep], flat[tp]
        ax, ay, bx, by = points[a, 0], points[a, 1], points[b, 0], points[b, 1]
        cx, cy, dx, dy = points[c, 0], points[c, 1], points[d, 0], points[d, 1]
        if plain:
            out[e] = incircle_nb_plain_ws(ax, ay, bx, by, cx, cy, dx, dy, w)
        else:
            out[e] = incircle_nb_ws(ax, ay, bx, by, cx, cy, dx, dy, w)


@njit(cache=True, nogil=True)
def _check_part(step, part, parts, points, triangles, orientation, halfedges, signs, counts, bucket, plain):
    """Part ``part`` of ``parts`` of one step of the check (see :func:`_check_steps`).

    A part takes the triangles ``[m*part/parts, m*(part+1)/parts)`` and their
    half-edges; in ``_MATCH``, the vertices whose buckets fill that share of
    ``bucket``. ``counts`` has one row per part; ``_OFFSETS`` is one call
    (part 0) that reads every row. Returns 0, or 1 when some triangle is not
    strictly counter-clockwise or undecided (``_ORIENT``, ``_ORIENT_COUNT``),
    2 when pairing failed (``_OFFSETS``, ``_MATCH``). ``plain``: every
    coordinate is within :func:`delcheck._kernels.plain_range`.
    """
    flat = triangles.reshape(-1)
    m = triangles.shape[0]
    t0, t1 = m * part // parts, m * (part + 1) // parts
    if step == _ORIENT or step == _ORIENT_COUNT:
        if _orient_range(points, triangles, orientation, t0, t1, plain) != 0:
            return 1
    if step == _COUNT or step == _ORIENT_COUNT:
        _count_range(flat, counts[part], 3 * t0, 3 * t1)
    elif step == _OFFSETS:
        return _offsets(counts)
    elif step == _SCATTER:
        _scatter_range(flat, counts[part], bucket, 3 * t0, 3 * t1)
    elif step == _MATCH:
        ends = counts[parts - 1]
        n = ends.shape[0]
        v0 = 0 if part == 0 else np.searchsorted(ends, 3 * t0, side="right")
        v1 = n if part == parts - 1 else np.searchsorted(ends, 3 * t1, side="right")
        if _match_range(ends, bucket, halfedges, v0, v1) != 0:
            return 2
    elif step == _INCIRCLE:
        _incircle_range(points, flat, halfedges, signs, 3 * t0, 3 * t1, plain)
    return 0


@njit(cache=True, nogil=True)
def _scan(points, source, triangles, used, copy):
    """The pass of :func:`scan_arrays`; returns its flags."""
    status = 0
    plain = True
    for i in range(points.shape[0]):
        for j in range(points.shape[1]):
            x = points[i, j]
            if not math.isfinite(x):
                status = NONFINITE
                plain = False
                break
            a = abs(x)
            if j < 2 and a != 0.0 and not (_PLAIN_LO <= a <= _PLAIN_HI):  # as plain_range
                plain = False
        if status != 0:
            break
    if plain:
        status |= PLAIN
    n = points.shape[0]
    for t in range(source.shape[0]):
        a, b, c = source[t, 0], source[t, 1], source[t, 2]
        if copy:
            triangles[t, 0], triangles[t, 1], triangles[t, 2] = a, b, c
        if a < 0 or a >= n or b < 0 or b >= n or c < 0 or c >= n:
            status |= OUT_OF_RANGE
            continue
        if a == b or b == c or a == c:
            status |= REPEATED
        used[a] = True
        used[b] = True
        used[c] = True
    return status


def scan_arrays(points: np.ndarray, triangles: np.ndarray, *, copy: bool = True):
    """The int64 triangles and the cheap checks of every coordinate and index, in one pass.

    The checks of :func:`delcheck.validity.validate` before the orientation,
    each a numpy pass over the arrays there, share this one pass (with the
    copy) and only flag; the caller's numpy passes then explain a flag.

    Parameters
    ----------
    points : ndarray of float64, shape (n, k)
    triangles : ndarray of int, shape (m, 3)
        Never written into.
    copy : bool, default True
        As for :func:`delcheck.validity.validate`: with False, int64
        ``triangles`` are returned themselves.

    Returns
    -------
    triangles : ndarray of int64, shape (m, 3)
        ``triangles.astype(np.int64, copy=copy)``.
    flags : int
        ``NONFINITE`` when some coordinate is NaN or infinite, ``OUT_OF_RANGE``
        when some index is outside ``[0, n)``, ``REPEATED`` when a triangle
        with indices in range repeats one. Without ``NONFINITE``, ``PLAIN``
        exactly when :func:`delcheck._kernels.plain_range` holds (the
        ``plain`` of :func:`check_arrays`).
    used : ndarray of bool, shape (n,)
        The vertices of the triangles whose indices are all in range.
    """
    points = np.ascontiguousarray(points, dtype=np.float64)
    copying = copy and triangles.dtype == np.int64 and triangles.flags.c_contiguous
    if copying:
        source, out = triangles, np.empty(triangles.shape, dtype=np.int64)  # the pass copies
    else:
        out = triangles.astype(np.int64, copy=copy)
        source = np.ascontiguousarray(out)
    used = np.zeros(len(points), dtype=np.bool_)
    flags = int(_scan(points, source, out if copying else source, used, copying))
    return out, flags, used


def _default_parts() -> int:
    """2 when this process may run on two cores or more, else 1."""
    try:
        cores = len(os.sched_getaffinity(0))
    except (AttributeError, OSError):  # not Linux
        cores = os.cpu_count() or 1
    return 2 if cores >= 2 else 1


def _in_parts(step: int, parts: int, *args) -> list[int]:
    """Run one step as ``parts`` calls of :func:`_check_part`, one per thread; their statuses.

    The kernels release the GIL, so the parts run on as many cores. This
    thread runs part 0 and waits for the others.
    """
    statuses = [0] * parts
    errors: list[BaseException] = []

    def run(k: int) -> None:
        try:
            statuses[k] = int(_check_part(step, k, parts, *args))
        except BaseException as exc:  # noqa: BLE001 - re-raised in the calling thread
            errors.append(exc)

    workers = [threading.Thread(target=run, args=(k,), name=f"delcheck-check-{k}") for k in range(1, parts)]
    for worker in workers:
        worker.start()
    run(0)
    for worker in workers:
        worker.join()
    if errors:
        raise errors[0]
    return statuses


def _check_steps(points, triangles, orientation, halfedges, signs, parts: int, *, orient: bool, pair: bool,
                 incircle: bool, plain: bool | None = None) -> int:
    """Orientation, pairing and in-circle signs, each step split over ``parts`` threads.

    Stops after the orientation (returns 1) when some triangle is not strictly
    counter-clockwise, and after the pairing (returns 2) when it fails;
    returns 0 when every step asked for ran. The arrays are the same for
    every ``parts``. ``plain``: :func:`delcheck._kernels.plain_range` of
    ``points``, when the caller knows it (else computed here, once).
    """
    if parts < 1:
        raise ValueError("parts must be at least 1")
    if plain is None:
        plain = bool(plain_range(points)) if orient or incircle else False  # (pairing reads no point)
    counts = np.empty((parts, len(points) if pair else 0), dtype=np.int64)
    bucket = np.empty(len(halfedges) if pair else 0, dtype=np.int64)
    args = (points, triangles, orientation, halfedges, signs, counts, bucket, bool(plain))
    first = _ORIENT_COUNT if orient and pair else (_ORIENT if orient else _COUNT)
    if (orient or pair) and any(_in_parts(first, parts, *args)):
        return 1
    if pair:
        if len(points) > _MAX_PACKED_VERTEX or len(halfedges) > _MAX_PACKED_HALFEDGE:
            return 2  # beyond the packed bucket words: the numpy path pairs them
        if _check_part(_OFFSETS, 0, parts, *args) != 0:
            return 2
        _in_parts(_SCATTER, parts, *args)
        if any(_in_parts(_MATCH, parts, *args)):
            return 2
        del args, bucket  # its memory is free again for the signs' step and the caller
    if incircle:
        _in_parts(_INCIRCLE, parts, points, triangles, orientation, halfedges, signs, counts,
                  np.empty(0, dtype=np.int64), bool(plain))
    return 0


def check_arrays(points: np.ndarray, triangles: np.ndarray, *, parts: int | None = None, incircle: bool = True,
                 plain: bool | None = None):
    """Orientation, twins and in-circle signs of a mesh in one compiled pass.

    Parameters
    ----------
    points : ndarray of float64, shape (n, 2)
    triangles : ndarray of int, shape (m, 3)
    parts : int, optional
        Threads to split the work over; by default 2 when the process may
        use two cores, else 1. The result does not depend on it.
    incircle : bool, default True
        With False, the in-circle step is skipped and ``signs`` is None.
    plain : bool, optional
        :func:`delcheck._kernels.plain_range` of ``points``, when known
        (:func:`scan_arrays` gives it); by default computed here.

    Returns
    -------
    orientation : ndarray of int8, shape (m,)
    halfedges : ndarray of int64, shape (3m,) or None
        None unless every triangle is counter-clockwise and pairing succeeded.
    signs : ndarray of int8, shape (3m,) or None
        As :func:`incircle_halfedges_fast`, when ``halfedges`` is not None
        (and ``incircle``).
    """
    points = np.ascontiguousarray(points)
    triangles = np.ascontiguousarray(triangles, dtype=np.int64)
    orientation = np.empty(len(triangles), dtype=np.int8)
    halfedges = np.empty(3 * len(triangles), dtype=np.int64)  # all written when pairing succeeds
    signs = np.empty(3 * len(triangles) if incircle else 0, dtype=np.int8)
    parts = _default_parts() if parts is None else parts
    if _check_steps(points, triangles, orientation, halfedges, signs, parts, orient=True, pair=True,
                    incircle=incircle, plain=plain):
        return orientation, None, None
    return orientation, halfedges, signs if incircle else None


def pair_halfedges_fast(triangles: np.ndarray, n_points: int, *, parts: int | None = None) -> np.ndarray | None:
    """Twins of every half-edge, or None when the mesh needs the numpy path.

    Parameters
    ----------
    triangles : ndarray of int64, shape (m, 3)
    n_points : int
    parts : int, optional
        As for :func:`check_arrays`.

    Returns
    -------
    ndarray of int64, shape (3m,) or None
        As :attr:`delcheck.mesh.HalfedgePairing.halfedges`; None when some
        edge is non-manifold or folded (call :func:`delcheck.mesh.pair_halfedges`
        for the findings) or a vertex has too many edges for this method.
    """
    triangles = np.ascontiguousarray(triangles, dtype=np.int64)
    halfedges = np.empty(triangles.size, dtype=np.int64)  # all written when pairing succeeds
    points = np.empty((int(n_points), 2))  # only its length is read
    unused = np.empty(0, dtype=np.int8)
    parts = _default_parts() if parts is None else parts
    status = _check_steps(points, triangles, unused, halfedges, unused, parts, orient=False, pair=True,
                          incircle=False)
    return halfedges if status == 0 else None


def orient_triangles_fast(points: np.ndarray, triangles: np.ndarray) -> np.ndarray:
    """``orient2d`` of every triangle; may hold ``UNDECIDED`` (int8, shape (m,))."""
    out = np.empty(len(triangles), dtype=np.int8)
    unused = np.empty(0, dtype=np.int64)
    _check_steps(np.ascontiguousarray(points), np.ascontiguousarray(triangles, dtype=np.int64), out, unused,
                 np.empty(0, dtype=np.int8), 1, orient=True, pair=False, incircle=False)
    return out


def incircle_halfedges_fast(points: np.ndarray, triangles: np.ndarray, halfedges: np.ndarray, *,
                            parts: int | None = None) -> np.ndarray:
    """The in-circle sign of every interior half-edge ``e < halfedges[e]``.

    Returns
    -------
    ndarray of int8, shape (3m,)
        The sign for each tested half-edge, ``-1`` for the others (boundary
        half-edges and the larger twin); may hold ``UNDECIDED``.
    """
    out = np.empty(len(halfedges), dtype=np.int8)
    parts = _default_parts() if parts is None else parts
    _check_steps(np.ascontiguousarray(points), np.ascontiguousarray(triangles, dtype=np.int64),
                 np.empty(0, dtype=np.int8), np.ascontiguousarray(halfedges, dtype=np.int64), out, parts,
                 orient=False, pair=False, incircle=True)
    return out


@njit(cache=True, nogil=True)
def _not_strictly_inside(points, polygon, out):
    w = workspace()
    k = polygon.shape[0]
    plain = plain_range(points)
    for p in range(points.shape[0]):
        x, y = points[p, 0], points[p, 1]
        result = 0  # strictly inside until an edge says otherwise
        for i in range(k):
            a, b = polygon[i], polygon[i + 1 if i + 1 < k else 0]
            if plain:
                s = orient2d_nb_plain_ws(points[a, 0], points[a, 1], points[b, 0], points[b, 1], x, y, w)
            else:
                s = orient2d_nb_ws(points[a, 0], points[a, 1], points[b, 0], points[b, 1], x, y, w)
            if s == UNDECIDED:
                result = UNDECIDED
                break
            if s <= 0:
                result = 1
                break
        out[p] = result


def not_strictly_inside_fast(points: np.ndarray, polygon: np.ndarray) -> np.ndarray:
    """For each point: 1 if not strictly left of every edge of ``polygon``, 0 if it is.

    Parameters
    ----------
    points : ndarray of float64, shape (n, 2)
    polygon : ndarray of int64, shape (k,)
        Vertex ids of a counter-clockwise convex polygon.

    Returns
    -------
    ndarray of int8, shape (n,)
        May hold ``UNDECIDED``.
    """
    out = np.empty(len(points), dtype=np.int8)
    _not_strictly_inside(np.ascontiguousarray(points), np.ascontiguousarray(polygon, dtype=np.int64), out)
    return out


@njit(cache=True, nogil=True)
def _extremes(points, cos, sin, out):
    best = np.full(cos.shape[0], -np.inf)
    for p in range(points.shape[0]):
        x, y = points[p, 0], points[p, 1]
        for k in range(cos.shape[0]):
            v = x * cos[k] + y * sin[k]
            if v > best[k]:
                best[k] = v
                out[k] = p


def extremes_fast(points: np.ndarray, directions: np.ndarray) -> np.ndarray:
    """For each unit direction (k, 2), the id of a point extreme in it (float: any point will do)."""
    out = np.zeros(len(directions), dtype=np.int64)
    _extremes(np.ascontiguousarray(points), np.ascontiguousarray(directions[:, 0]),
              np.ascontiguousarray(directions[:, 1]), out)
    return out


@njit(cache=True, nogil=True)
def _hull_candidates(points, cos, sin, outside):
    """Akl-Toussaint in one pass: mark the points that may be hull corners.

    The filter polygon is the exact convex hull (monotone chain) of the points
    extreme in the given directions. Returns -1 when an orientation was
    undecided there (the caller uses the numpy path), else the polygon size.
    """
    k = cos.shape[0]
    extreme = np.zeros(k, dtype=np.int64)
    _extremes(points, cos, sin, extreme)
    ids = np.unique(extreme)
    # Lexicographic order of the few extreme points (insertion sort).
    for i in range(1, ids.shape[0]):
        j = i
        while j > 0 and (points[ids[j], 0] < points[ids[j - 1], 0] or (
                points[ids[j], 0] == points[ids[j - 1], 0] and points[ids[j], 1] < points[ids[j - 1], 1])):
            ids[j], ids[j - 1] = ids[j - 1], ids[j]
            j -= 1
    w = workspace()
    hull = np.empty(2 * ids.shape[0] + 1, dtype=np.int64)
    h = 0
    for rev in range(2):
        base = h
        for i in range(ids.shape[0]):
            v = ids[i] if rev == 0 else ids[ids.shape[0] - 1 - i]
            while h - base >= 2:
                a, b = hull[h - 2], hull[h - 1]
                s = orient2d_nb_ws(points[a, 0], points[a, 1], points[b, 0], points[b, 1],
                                   points[v, 0], points[v, 1], w)
                if s == UNDECIDED:
                    return -1
                if s > 0:
                    break
                h -= 1
            hull[h] = v
            h += 1
        h -= 1  # the chain's last point starts the other chain
    polygon = hull[:h]
    if h < 3:
        for p in range(points.shape[0]):
            outside[p] = 1
        return h
    _not_strictly_inside(points, polygon, outside)
    return h


def hull_candidates_fast(points: np.ndarray, directions: np.ndarray) -> np.ndarray | None:
    """Ids of the points that may be convex hull corners (the others provably are not).

    Returns None when the filter polygon needs the exact integer path.
    """
    outside = np.empty(len(points), dtype=np.int8)
    status = _hull_candidates(np.ascontiguousarray(points), np.ascontiguousarray(directions[:, 0]),
                              np.ascontiguousarray(directions[:, 1]), outside)
    if status < 0:
        return None
    candidates = np.flatnonzero(outside)
    undecided = outside[candidates] == UNDECIDED
    if undecided.any():
        return None
    return candidates


def warm_up() -> None:
    """Load (or compile) every kernel the check of a large mesh calls, on a tiny mesh.

    :func:`delcheck._dispatch.preload` runs this in a background thread. The
    arguments have the types the real calls pass, so the real calls find the
    loaded code.
    """
    points = np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [1.0, 1.0]])
    triangles = np.array([[0, 1, 2], [1, 3, 2]], dtype=np.int64)
    scan_arrays(points, triangles)
    check_arrays(points, triangles, parts=1)
    angles = np.arange(16) * (np.pi / 8)
    hull_candidates_fast(points, np.stack([np.cos(angles), np.sin(angles)], axis=1))
