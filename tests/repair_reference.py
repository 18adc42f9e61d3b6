"""The flip loop written out in pure Python, the tests' reference for the kernels: slow and obviously equivalent."""

from __future__ import annotations

import numpy as np

from delcheck._repair.work import Work
from delcheck.mesh import next_halfedge, pair_halfedges, prev_halfedge
from delcheck.predicates import incircle


def lawson_reference(points, triangles, halfedges=None, fixed=None):
    """The same Lawson loop as the ``lawson`` kernel (all edges queued), in pure Python.

    Slow; exists so tests can compare the compiled kernel with an obviously
    equivalent implementation (same stack discipline, hence the same result).

    Parameters
    ----------
    points : ndarray (n, 2)
    triangles : ndarray (m, 3), CCW
    halfedges : ndarray (3m,), optional
    fixed : ndarray of bool (3m,), optional
        Half-edges that must not be flipped.

    Returns
    -------
    triangles : ndarray (m, 3)
    flips : int
    """
    points = np.asarray(points, dtype=np.float64)
    T = np.asarray(triangles, dtype=np.int64).reshape(-1).copy()
    H = (
        pair_halfedges(T.reshape(-1, 3), len(points)).halfedges
        if halfedges is None
        else np.asarray(halfedges, dtype=np.int64)
    ).copy()
    F = np.zeros(len(T), dtype=np.uint8) if fixed is None else np.asarray(fixed, dtype=np.uint8).copy()
    T, H, F = T.tolist(), H.tolist(), F.tolist()
    instack = [0] * len(T)
    stack = [e for e in range(len(T)) if H[e] > e and not F[e] and not F[H[e]]]
    for e in stack:
        instack[e] = 1

    def push(e):
        t = H[e]
        if t < 0 or F[e] or instack[e] or instack[t]:
            return
        instack[e] = 1
        stack.append(e)

    flips = 0
    while stack:
        e = stack.pop()
        instack[e] = 0
        tw = H[e]
        if tw < 0 or F[e]:
            continue
        a, b, c, d = T[e], T[next_halfedge(e)], T[prev_halfedge(e)], T[prev_halfedge(tw)]
        s = int(incircle(points[c], points[a], points[b], points[d]))
        if s <= 0:
            continue
        al, ar, br, bl = next_halfedge(e), prev_halfedge(e), next_halfedge(tw), prev_halfedge(tw)
        p0, p1 = T[ar], T[bl]
        T[e], T[tw] = p1, p0
        hbl, har, fbl, far = H[bl], H[ar], F[bl], F[ar]
        H[e] = hbl
        if hbl >= 0:
            H[hbl] = e
        F[e] = fbl
        H[tw] = har
        if har >= 0:
            H[har] = tw
        F[tw] = far
        H[ar], H[bl] = bl, ar
        F[ar] = F[bl] = 0
        for x in (e, al, tw, br):
            push(x)
        flips += 1
    return np.array(T, dtype=np.int64).reshape(-1, 3), flips


def lawson(points, triangles, halfedges=None, fixed=None):
    """The compiled flip loop from a full check; same interface as :func:`lawson_reference`."""
    points = np.asarray(points, dtype=np.float64)
    tris = np.asarray(triangles, dtype=np.int64).reshape(-1, 3)
    H = pair_halfedges(tris, len(points)).halfedges if halfedges is None else np.asarray(halfedges, np.int64)
    w = Work(points, tris, H, len(tris))
    if fixed is not None:
        w.fixed[: 3 * len(tris)] = np.asarray(fixed, dtype=np.uint8)
    w.push_all()
    w.lawson()
    return w.triangles(), w.flips
