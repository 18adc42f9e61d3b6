"""Compiled kernels for checking large meshes: one pass per step, no temporaries.

The numpy paths in :mod:`delcheck.mesh`, :mod:`delcheck.validity` and
:mod:`delcheck.star` are the reference; these kernels compute the same arrays
in O(m) compiled loops, for meshes large enough that numpy's sorting and
temporaries dominate (see :mod:`delcheck._dispatch`). Each predicate call goes
through the exact kernels of :mod:`delcheck._kernels`; a call they cannot
decide (coordinates spanning extreme exponent ranges) is marked
``UNDECIDED`` here and settled by the caller with the Python-integer path.

numba is imported only when this module is, so small meshes and ``--help``
never pay for it.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from ._kernels import UNDECIDED, incircle_nb_ws, orient2d_nb_ws, workspace

__all__ = ["check_arrays", "pair_halfedges_fast", "orient_triangles_fast", "incircle_halfedges_fast",
           "not_strictly_inside_fast", "UNDECIDED"]


# A vertex with more incident edges than this sends pairing to the numpy path
# (the per-vertex matching below is quadratic in the vertex degree).
_MAX_BUCKET = 256


@njit(cache=True, nogil=True)
def _pair(triangles, n_points, halfedges):
    """Twins by bucketing half-edges on their smaller endpoint.

    Returns 0 when every edge is used once or twice in opposite directions,
    1 when some edge is non-manifold or folded (the caller then asks the numpy
    path for the details), 2 when a vertex is too busy for this method.
    """
    flat = triangles.reshape(-1)
    m3 = flat.shape[0]
    count = np.zeros(n_points + 1, dtype=np.int64)
    for e in range(m3):
        en = e - 2 if e % 3 == 2 else e + 1
        count[min(flat[e], flat[en]) + 1] += 1
    for v in range(n_points):
        if count[v + 1] > _MAX_BUCKET:
            return 2
        count[v + 1] += count[v]
    fill = count[:-1].copy()
    # One packed word per half-edge, (larger endpoint, direction, id), so the
    # matching below reads each bucket sequentially.
    bucket = np.empty(m3, dtype=np.int64)
    for e in range(m3):
        en = e - 2 if e % 3 == 2 else e + 1
        a, b = flat[e], flat[en]
        lo = min(a, b)
        bucket[fill[lo]] = (max(a, b) << 33) | (np.int64(a < b) << 32) | e
        fill[lo] += 1
    low32 = (np.int64(1) << 32) - 1
    for v in range(n_points):
        start, end = count[v], count[v + 1]
        for p in range(start, end):
            word = bucket[p]
            if word < 0:
                continue  # already paired
            hi, up = word >> 33, (word >> 32) & 1
            mate = -1
            for q in range(p + 1, end):
                other = bucket[q]
                if other >= 0 and other >> 33 == hi:
                    if mate != -1 or (other >> 32) & 1 == up:
                        return 1  # used three times, or twice in one direction
                    mate = q
            if mate != -1:
                e, f = word & low32, bucket[mate] & low32
                halfedges[e] = f
                halfedges[f] = e
                bucket[mate] = -1
    return 0


@njit(cache=True, nogil=True)
def _check(points, triangles, orientation, halfedges, signs):
    """Orientation, pairing and the in-circle test in one compiled entry point.

    (numba loads each cached function separately at start-up, ~0.1 s each.)
    Returns 0 when all three ran; 1 when some triangle is not strictly
    counter-clockwise (or undecided) and 2 when pairing failed: the caller
    then takes the step-by-step path, which explains the findings.
    """
    _orient_triangles(points, triangles, orientation)
    for t in range(orientation.shape[0]):
        if orientation[t] != 1:
            return 1
    if _pair(triangles, points.shape[0], halfedges) != 0:
        return 2
    _incircle_halfedges(points, triangles.reshape(-1), halfedges, signs)
    return 0


def check_arrays(points: np.ndarray, triangles: np.ndarray):
    """Orientation, twins and in-circle signs of a mesh in one compiled pass.

    Returns
    -------
    orientation : ndarray of int8, shape (m,)
    halfedges : ndarray of int64, shape (3m,) or None
        None unless every triangle is counter-clockwise and pairing succeeded.
    signs : ndarray of int8, shape (3m,) or None
        As :func:`incircle_halfedges_fast`, when ``halfedges`` is not None.
    """
    points = np.ascontiguousarray(points)
    triangles = np.ascontiguousarray(triangles, dtype=np.int64)
    orientation = np.empty(len(triangles), dtype=np.int8)
    halfedges = np.full(3 * len(triangles), -1, dtype=np.int64)
    signs = np.empty(3 * len(triangles), dtype=np.int8)
    if _check(points, triangles, orientation, halfedges, signs) != 0:
        return orientation, None, None
    return orientation, halfedges, signs


def pair_halfedges_fast(triangles: np.ndarray, n_points: int) -> np.ndarray | None:
    """Twins of every half-edge, or None when the mesh needs the numpy path.

    Parameters
    ----------
    triangles : ndarray of int64, shape (m, 3)
    n_points : int

    Returns
    -------
    ndarray of int64, shape (3m,) or None
        As :attr:`delcheck.mesh.HalfedgePairing.halfedges`; None when some
        edge is non-manifold or folded (call :func:`delcheck.mesh.pair_halfedges`
        for the findings) or a vertex has too many edges for this method.
    """
    halfedges = np.full(3 * len(triangles), -1, dtype=np.int64)
    status = _pair(np.ascontiguousarray(triangles, dtype=np.int64), int(n_points), halfedges)
    return halfedges if status == 0 else None


@njit(cache=True, nogil=True)
def _orient_triangles(points, triangles, out):
    w = workspace()
    for t in range(triangles.shape[0]):
        a, b, c = triangles[t, 0], triangles[t, 1], triangles[t, 2]
        out[t] = orient2d_nb_ws(points[a, 0], points[a, 1], points[b, 0], points[b, 1],
                                points[c, 0], points[c, 1], w)


def orient_triangles_fast(points: np.ndarray, triangles: np.ndarray) -> np.ndarray:
    """``orient2d`` of every triangle; may hold ``UNDECIDED`` (int8, shape (m,))."""
    out = np.empty(len(triangles), dtype=np.int8)
    _orient_triangles(np.ascontiguousarray(points), np.ascontiguousarray(triangles, dtype=np.int64), out)
    return out


@njit(cache=True, nogil=True)
def _incircle_halfedges(points, flat, halfedges, out):
    w = workspace()
    for e in range(flat.shape[0]):
        twin = halfedges[e]
        if twin <= e:
            out[e] = -1
            continue
        en = e - 2 if e % 3 == 2 else e + 1
        ep = e + 2 if e % 3 == 0 else e - 1
        tp = twin + 2 if twin % 3 == 0 else twin - 1
        a, b, c, d = flat[e], flat[en], flat[ep], flat[tp]
        out[e] = incircle_nb_ws(points[a, 0], points[a, 1], points[b, 0], points[b, 1],
                                points[c, 0], points[c, 1], points[d, 0], points[d, 1], w)


def incircle_halfedges_fast(points: np.ndarray, triangles: np.ndarray, halfedges: np.ndarray) -> np.ndarray:
    """The in-circle sign of every interior half-edge ``e < halfedges[e]``.

    Returns
    -------
    ndarray of int8, shape (3m,)
        The sign for each tested half-edge, ``-1`` for the others (boundary
        half-edges and the larger twin); may hold ``UNDECIDED``.
    """
    out = np.empty(len(halfedges), dtype=np.int8)
    _incircle_halfedges(np.ascontiguousarray(points), np.ascontiguousarray(triangles, dtype=np.int64).reshape(-1),
                        np.ascontiguousarray(halfedges), out)
    return out


@njit(cache=True, nogil=True)
def _not_strictly_inside(points, polygon, out):
    w = workspace()
    k = polygon.shape[0]
    for p in range(points.shape[0]):
        x, y = points[p, 0], points[p, 1]
        result = 0  # strictly inside until an edge says otherwise
        for i in range(k):
            a, b = polygon[i], polygon[(i + 1) % k]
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
