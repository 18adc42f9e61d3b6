"""Build the Delaunay triangulation from the points, and put a rebuild into the input's slots."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from ..errors import InvalidMeshError, UsageError
from ..mesh import duplicate_groups, pair_halfedges
from ..predicates import orient2d_scalar
from .far import Speculation
from .kernels import SWEEP_COLLINEAR, SWEEP_UNDECIDED, RawBuild, finish, kernels, rebuild_raw
from .result import InPlace, Stats
from .work import Work

_COLLINEAR = "all points are collinear: there is no 2D triangulation"


def sweep_exact(order: list[int], px, py) -> list[tuple[int, int, int]]:
    """Pure-Python x-sorted sweep triangulation (the ``sweep`` kernel's fallback), CCW triangles."""
    o = lambda a, b, c: orient2d_scalar(px[a], py[a], px[b], py[b], px[c], py[c])  # noqa: E731
    k = 2
    while k < len(order) and o(order[0], order[1], order[k]) == 0:
        k += 1
    chain, apex = order[:k], order[k]
    s = o(order[0], order[1], apex)
    tris = [((chain[i], chain[i + 1], apex) if s > 0 else (chain[i + 1], chain[i], apex)) for i in range(k - 1)]
    hull = chain + [apex] if s > 0 else chain[::-1] + [apex]
    for p in order[k + 1 :]:
        h = len(hull)
        vis = [o(hull[i], hull[(i + 1) % h], p) < 0 for i in range(h)]
        start = next(i for i in range(h) if vis[i] and not vis[i - 1])
        hull = hull[start:] + hull[:start]
        nvis = sum(vis)
        for i in range(nvis):
            tris.append((hull[i + 1], hull[i], p))
        hull = [hull[0], p] + hull[nvis:]
    return tris


def build(points: np.ndarray, ids: np.ndarray) -> Work:
    """A Delaunay triangulation of the points ``ids`` (distinct).

    Incremental insertion (the ``rebuild`` kernel); when an exact kernel was
    undecided there, an x-sorted sweep and Lawson flips, which settle such
    calls in Python.
    """
    if len(ids) < 3:
        raise InvalidMeshError(f"cannot triangulate {len(ids)} distinct points: at least 3 are needed")
    rk = kernels()
    px = np.ascontiguousarray(points[:, 0], dtype=np.float64)
    py = np.ascontiguousarray(points[:, 1], dtype=np.float64)
    built = rebuild_raw(px, py, ids)
    if built.status == rk.BUILD_OK:
        tri, keys = finish(built, len(points))
        w = Work(points, tri, None, len(tri))
        w.H = np.zeros(0, dtype=np.int64)  # twins are not linked; the edges are only counted
        w.edges = len(keys)
        return w
    if built.status == rk.BUILD_COLLINEAR:
        raise InvalidMeshError(_COLLINEAR)
    w = Work(points, np.zeros((0, 3), dtype=np.int64), np.zeros(0, dtype=np.int64), 2 * len(ids))
    w.exact_fallbacks += 1  # an exact kernel was undecided
    order = ids[np.lexsort((points[ids, 1], points[ids, 0]))]
    w.H[:] = -1  # the sweep links twins only; every other half-edge is boundary
    m = int(rk.sweep(order, w.px, w.py, w.T, w.H))
    if m == SWEEP_COLLINEAR:
        raise InvalidMeshError(_COLLINEAR)
    if m == SWEEP_UNDECIDED:
        w.exact_fallbacks += 1
        tris = np.array(sweep_exact(order.tolist(), *w.xy_lists), dtype=np.int64)
        if not len(tris):
            raise InvalidMeshError(_COLLINEAR)
        m = len(tris)
        w.T[: 3 * m] = tris.reshape(-1)
        w.H[: 3 * m] = pair_halfedges(tris, len(points)).halfedges
    w.m = m
    w.push_all()
    w.lawson()
    return w


def rebuild_from_points(
    points: np.ndarray, lines_in: np.ndarray, stand_in: np.ndarray | None = None
) -> tuple[Work, np.ndarray]:
    """The Delaunay triangulation of the points alone, one vertex per point.

    Repeated coordinates are one point (the point set is a set): the copy
    ``stand_in`` (a validation's ``vertex_map``) names is triangulated, by
    default the lowest-numbered one, and the others are left unused (as
    Qhull and Triangle leave them). Returns the work and the vertex map.
    """
    if len(lines_in):
        raise UsageError(
            "a rebuild from the points cannot keep constraint segments (lines); "
            "repair the connectivity or drop the lines"
        )
    if not np.isfinite(points).all():
        bad = int(np.count_nonzero(~np.isfinite(points).all(axis=1)))
        raise InvalidMeshError(f"{bad} vertices have NaN or infinite coordinates")
    n = len(points)
    vertex_map = duplicate_groups(points) if stand_in is None else stand_in
    reps = np.flatnonzero(vertex_map == np.arange(n))
    return build(points, reps), vertex_map


def place_rebuilt(
    points: np.ndarray,
    tris_in: np.ndarray,
    flags: np.ndarray,
    vertex_map: np.ndarray,
    w: Work,
    speculation: Speculation | None = None,
    exact_flags: Callable[[], np.ndarray] | None = None,
) -> InPlace | None:
    """The far path of :func:`delcheck._repair.inplace.repair_in_place`: the rebuild, in the input's slots.

    None when the flips must go on instead (the build was undecided, or has
    another number of triangles: the input does not cover the hull of all
    its points). When the build met cocircular points, the Delaunay
    triangulation is not unique: then every input edge that is a Delaunay
    edge but not in the build is brought in by flipping cocircular edges
    (the ``reconcile`` kernel), so that, as with the flips, every input edge
    with an empty circle is kept.

    ``flags``: the ``edge_flags`` kernel's. Its failing bits only narrow the
    search (an input edge or triangle that fails is in no Delaunay
    triangulation), except for the cocircular case, which needs them all:
    when ``flags`` was made without the signs, ``exact_flags()`` gives them
    then.
    """
    rk = kernels()
    n = len(points)
    nn = np.int64(max(n, 1))
    reps = np.flatnonzero(vertex_map == np.arange(n))
    built: RawBuild | None = None
    finished = None
    if speculation is not None and len(reps) == n:
        built, finished = speculation.result()
    if built is None or built.status == rk.BUILD_CANCELLED:
        built, finished = rebuild_raw(w.px, w.py, reps), None
    m = len(tris_in)
    if built.status != rk.BUILD_OK:
        return None
    tri, rebuilt_keys = finished if finished is not None else finish(built, n)
    if len(tri) != m:
        return None
    tris_in = np.ascontiguousarray(tris_in, dtype=np.int64)
    if built.degenerate and exact_flags is not None:
        flags = exact_flags()
    # Once this succeeds the flips are abandoned, and their arrays hold the results (fresh ones
    # would cost page faults); until then, a paused flip loop's stack must survive.
    input_keys = w.stack[: 3 * m] if w.sp == 0 else np.empty(3 * m, dtype=np.int64)
    input_keys = input_keys[: rk.input_edge_keys(tris_in, flags, nn, input_keys)]
    flips = 0
    if built.degenerate:
        missing = rk.sorted_difference(np.sort(input_keys), np.sort(rebuilt_keys))
        rank = np.empty(n, dtype=np.int64)
        rank[built.order] = np.arange(len(built.order))
        status, flips = rk.reconcile(
            built.triangles,
            built.halfedges,
            built.triangle_count,
            built.coords,
            rank[missing // nn],
            rank[missing % nn],
        )
        if status != rk.BUILD_OK:
            return None
        tri, rebuilt_keys = finish(built, n)
    out = w.T[: 3 * m].reshape(m, 3)
    src = w.H[:m]
    rk.rebuild_stats(tri, tris_in, flags, out, src)

    def stats() -> Stats:
        total = len(rebuilt_keys)
        na, nb = rk.shared_candidates(rebuilt_keys, input_keys)
        a, b = np.sort(rebuilt_keys[:na]), np.sort(input_keys[:nb])
        return Stats(src, total - int(rk.count_common(a, b)))

    return InPlace(
        triangles=out,
        lines=np.zeros((0, 2), dtype=np.int64),
        expected_unused=np.zeros(0, dtype=np.int64),
        flips=w.flips + int(flips),
        exact_fallbacks=w.exact_fallbacks,
        all_used=True,
        stats=stats,
    )
