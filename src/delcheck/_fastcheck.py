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

__all__ = ["pair_halfedges_fast", "orient_triangles_fast", "incircle_halfedges_fast",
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
    # Each bucket holds (half-edge, larger endpoint, direction) contiguously,
    # so matching reads memory sequentially.
    bucket_e = np.empty(m3, dtype=np.int64)
    bucket_hi = np.empty(m3, dtype=np.int64)
    bucket_up = np.empty(m3, dtype=np.bool_)
    for e in range(m3):
        en = e - 2 if e % 3 == 2 else e + 1
        a, b = flat[e], flat[en]
        lo = min(a, b)
        k = fill[lo]
        bucket_e[k] = e
        bucket_hi[k] = max(a, b)
        bucket_up[k] = a < b
        fill[lo] += 1
    for v in range(n_points):
        start, end = count[v], count[v + 1]
        for p in range(start, end):
            if bucket_hi[p] < 0:
                continue  # already paired
            hi = bucket_hi[p]
            mate = -1
            for q in range(p + 1, end):
                if bucket_hi[q] == hi:
                    if mate != -1 or bucket_up[q] == bucket_up[p]:
                        return 1  # used three times, or twice in one direction
                    mate = q
            if mate != -1:
                halfedges[bucket_e[p]] = bucket_e[mate]
                halfedges[bucket_e[mate]] = bucket_e[p]
                bucket_hi[mate] = -1
    return 0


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
