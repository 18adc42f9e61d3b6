"""Is it a triangulation at all? Validity checks before any Delaunay verdict.

:func:`validate` turns raw ``points`` and ``triangles`` into a counter-clockwise
:class:`~delcheck.mesh.Mesh`, or explains with named findings why it cannot.

The global test, that no two triangles overlap, rests on one identity. For an
oriented mesh whose interior edges are each shared by two triangles running
them in opposite directions, the number of triangles covering a point equals
the winding number of the boundary around it. With every triangle
counter-clockwise, the triangles overlap nowhere exactly when that winding
number is at most 1, and it is constant on each side of a boundary that does
not cross itself. So the check is: no two boundary edges cross or touch, and
just left of each boundary loop the winding number is exactly 1. When the
boundary is one convex loop winding once through every convex hull vertex,
it is the hull, and no crossing test is needed.

>>> import numpy as np
>>> pts = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])
>>> v = validate(pts, np.array([[0, 1, 2], [0, 3, 2]]))
>>> v.valid, v.boundary_is_convex_hull, [f.code for f in v.findings]
(True, True, ['reoriented_triangles'])
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from fractions import Fraction

import numpy as np

from .engine import SEGMENT_PAIRS_PER_BLOCK, fast_kernels, threads
from .findings import ERROR, INFO, WARNING, Finding
from .mesh import HalfedgePairing, Mesh, duplicate_groups, next_halfedge, pair_halfedges
from .meshdata import points_array, triangles_array
from .predicates import orient2d, orient2d_scalar

__all__ = ["Validation", "validate", "is_valid", "is_valid_reason", "convex_hull"]


@dataclass
class Validation:
    """The outcome of :func:`validate`.

    Attributes
    ----------
    mesh : Mesh or None
        The counter-clockwise triangulation, or None when it is not valid.
    findings : list of Finding
    vertex_map : ndarray of int64, shape (n,)
        The vertex that stands for each input vertex: itself; the first
        vertex with the same coordinates when duplicates were merged; or,
        for an unused copy of a point (see ``duplicates``), the copy the
        triangles use (the first copy when none is used).
    unused_points : ndarray of int64
        Vertices no triangle uses, one per point: merged duplicates and
        unused copies are excluded (they stand for nothing else).
    boundary_is_convex_hull : bool
        The region covered is exactly the convex hull of all points.
    duplicates : ndarray of int64, shape (k, 2)
        Without ``merge_duplicates``: rows ``[copy, vertex]``, by copy, of the
        unused vertices whose coordinates repeat those of another vertex,
        which stands for them in ``vertex_map`` (the used copy, else the
        lowest-numbered one).
    halfedge_signs : ndarray of int8, shape (3m,) or None
        In-circle signs per half-edge when the compiled pass computed them
        (see :func:`delcheck._fastcheck.check_arrays`), for :func:`delcheck._star.edge_test`.
    """

    mesh: Mesh | None
    findings: list[Finding] = field(default_factory=list)
    vertex_map: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=np.int64))
    unused_points: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=np.int64))
    boundary_is_convex_hull: bool = False
    halfedge_signs: np.ndarray | None = None
    duplicates: np.ndarray = field(default_factory=lambda: np.zeros((0, 2), dtype=np.int64))

    @property
    def valid(self) -> bool:
        return self.mesh is not None and not any(f.severity == ERROR for f in self.findings)


# The findings of validate, one builder each (delcheck.distributed builds the same ones).


def nonfinite_finding(bad: np.ndarray) -> Finding:
    """``nonfinite_coordinates``: the vertices ``bad`` (increasing)."""
    return Finding.make(
        "nonfinite_coordinates", ERROR, f"{len(bad)} vertices have NaN or infinite coordinates", vertices=bad
    )


def no_triangles_finding() -> Finding:
    """``no_triangles``."""
    return Finding.make("no_triangles", ERROR, "the mesh has no triangle cells")


def out_of_range_finding(out: np.ndarray, n: int) -> Finding:
    """``index_out_of_range``: the triangles ``out`` (increasing) of a mesh on ``n`` vertices."""
    return Finding.make(
        "index_out_of_range", ERROR, f"{len(out)} triangles use vertex ids outside [0, {n})", triangles=out
    )


def repeated_index_finding(repeated: np.ndarray) -> Finding:
    """``repeated_index``: the triangles ``repeated`` (increasing)."""
    return Finding.make("repeated_index", ERROR, f"{len(repeated)} triangles repeat a vertex", triangles=repeated)


def merged_finding(merged: np.ndarray) -> Finding:
    """The warning that the vertices ``merged`` (each repeating a lower id's coordinates) were welded to it."""
    return Finding.make(
        "merged_duplicates", WARNING, f"{len(merged)} vertices with repeated coordinates were merged", vertices=merged
    )


def pinched_finding(pinched: np.ndarray) -> Finding:
    """``duplicate_points`` (error): used vertices ``pinched`` (increasing) that share coordinates."""
    return Finding.make(
        "duplicate_points",
        ERROR,
        f"{len(pinched)} vertices used by triangles share coordinates with another used vertex "
        "(--merge-duplicates welds them)",
        vertices=pinched,
    )


def copies_finding(duplicates: np.ndarray) -> Finding:
    """``duplicate_points`` (info): rows ``[copy, vertex]``, by copy (:attr:`Validation.duplicates`)."""
    shown = ", ".join(f"{int(c)} repeats {int(v)}" for c, v in duplicates[:3])
    more = f" and {len(duplicates) - 3} more" if len(duplicates) > 3 else ""
    return Finding.make(
        "duplicate_points",
        INFO,
        f"{len(duplicates)} unused vertices repeat the coordinates of another vertex, which stands for "
        f"them (the point set is a set): {shown}{more}",
        vertices=duplicates[:, 0],
    )


def zero_area_finding(flat: np.ndarray) -> Finding:
    """``zero_area_triangles``: the triangles ``flat`` (increasing)."""
    return Finding.make(
        "zero_area_triangles", ERROR, f"{len(flat)} triangles have zero area (collinear vertices)", triangles=flat
    )


def reoriented_finding(clockwise: np.ndarray) -> Finding:
    """``reoriented_triangles``: the triangles ``clockwise`` (increasing)."""
    return Finding.make(
        "reoriented_triangles",
        WARNING,
        f"{len(clockwise)} clockwise triangles were reoriented counter-clockwise",
        triangles=clockwise,
    )


def non_manifold_finding(edges: np.ndarray, triangles: np.ndarray) -> Finding:
    """``non_manifold_edges``: ``edges`` ``(i, j)``, ``i < j``, sorted; ``triangles`` using them (increasing)."""
    return Finding.make(
        "non_manifold_edges",
        ERROR,
        f"{len(edges)} edges are used by more than two triangles: " + _edges_text(edges),
        vertices=np.unique(edges),
        triangles=triangles,
        count=len(edges),
    )


def folded_finding(edges: np.ndarray, triangles: np.ndarray) -> Finding:
    """``folded_edges``: as :func:`non_manifold_finding`, for edges run twice in the same direction."""
    return Finding.make(
        "folded_edges",
        ERROR,
        f"{len(edges)} edges have both their triangles on the same side (folds or overlaps): " + _edges_text(edges),
        vertices=np.unique(edges),
        triangles=triangles,
        count=len(edges),
    )


def _edges_text(edges: np.ndarray, limit: int = 3) -> str:
    shown = ", ".join(f"({int(i)}, {int(j)})" for i, j in edges[:limit])
    return shown + (f" and {len(edges) - limit} more" if len(edges) > limit else "")


def _triangles_with_edges(triangles: np.ndarray, edges: np.ndarray) -> np.ndarray:
    if len(edges) == 0:
        return np.zeros(0, dtype=np.int64)
    n = int(max(triangles.max(), edges.max())) + 1
    wanted = np.unique(edges.min(axis=1) * n + edges.max(axis=1))
    a, b = triangles, np.roll(triangles, -1, axis=1)
    keys = np.minimum(a, b) * n + np.maximum(a, b)
    return np.flatnonzero(np.isin(keys, wanted).any(axis=1))


def _stand_ins(groups: np.ndarray, used: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The vertex standing for each vertex when repeated coordinates are one point (S is a set).

    Parameters
    ----------
    groups : ndarray of int64, shape (n,)
        :func:`delcheck.mesh.duplicate_groups`: the lowest-numbered vertex with the same coordinates.
    used : ndarray of bool, shape (n,)
        Vertices some triangle uses.

    Returns
    -------
    stand_in : ndarray of int64, shape (n,)
        The used vertex of each group, or its lowest-numbered one when none is used.
    pinched : ndarray of int64
        The used vertices of groups with more than one used vertex (an error:
        triangles meet at one point through two vertices).
    """
    n = len(groups)
    used_ids = np.flatnonzero(used)
    uses = np.bincount(groups[used_ids], minlength=n)
    pinched = used_ids[uses[groups[used_ids]] > 1]
    of_group = np.arange(n)
    of_group[groups[used_ids]] = used_ids
    return of_group[groups], pinched


def convex_hull(points: np.ndarray) -> np.ndarray:
    """Exact convex hull: the strictly convex corners, counter-clockwise.

    Parameters
    ----------
    points : ndarray of float64, shape (n, 2)
        Finite coordinates, no duplicates required.

    Returns
    -------
    ndarray of int64, shape (h,)
        Vertex ids of the hull corners; points on hull edges are not corners.

    Examples
    --------
    >>> import numpy as np
    >>> convex_hull(np.array([[0, 0], [2, 0], [1, 0], [1, 1], [2, 2], [0, 2.0]])).tolist()
    [0, 1, 4, 5]
    """
    points = np.asarray(points, dtype=np.float64)
    n = len(points)
    if n < 3:
        return np.arange(n)
    # Akl-Toussaint: points strictly inside a convex polygon of input points
    # cannot be hull corners. The polygon is the exact hull of the points that
    # are extreme in 16 directions (found in float: any input point will do).
    angles = np.arange(16) * (np.pi / 8)
    directions = np.stack([np.cos(angles), np.sin(angles)], axis=1)
    fast = fast_kernels(n // 2)
    candidates = fast.hull_candidates_fast(points, directions) if fast is not None else None
    if candidates is None:
        with np.errstate(over="ignore", invalid="ignore"):
            projected = points @ directions.T
        if not np.isfinite(projected).all():
            # Coordinates beyond half the largest float overflow the projection; the
            # halved points have the same extremes up to rounding (any point will do).
            projected = (points / 2) @ directions.T
        extreme = np.unique(np.argmax(projected, axis=0))
        polygon = extreme[_monotone_chain(points[extreme], np.lexsort((points[extreme, 1], points[extreme, 0])))]
        inside = np.full(n, len(polygon) >= 3)
        for a, b in zip(polygon, np.roll(polygon, -1)):
            inside &= orient2d(points[a], points[b], points) > 0
        candidates = np.flatnonzero(~inside)
    order = np.lexsort((points[candidates, 1], points[candidates, 0]))
    return candidates[_monotone_chain(points[candidates], order)]


def _monotone_chain(points: np.ndarray, order: np.ndarray) -> np.ndarray:
    """Andrew's monotone chain over ``points`` taken in lexicographic ``order``; strict corners only."""
    xs, ys = points[:, 0].tolist(), points[:, 1].tolist()

    def chain(indices):
        kept: list[int] = []
        for i in indices:
            while (
                len(kept) >= 2
                and orient2d_scalar(xs[kept[-2]], ys[kept[-2]], xs[kept[-1]], ys[kept[-1]], xs[i], ys[i]) <= 0
            ):
                kept.pop()
            kept.append(i)
        return kept

    idx = order.tolist()
    if len(idx) < 3:
        return np.array(idx[:1] if len(idx) and all(i == idx[0] for i in idx) else idx, dtype=np.int64)
    lower, upper = chain(idx), chain(idx[::-1])
    return np.array(lower[:-1] + upper[:-1], dtype=np.int64)


def _boundary_successor(halfedges: np.ndarray, boundary: np.ndarray) -> np.ndarray:
    """For each boundary half-edge a->b, the boundary half-edge leaving b next.

    It is found by rotating around b through the triangles on the left, so
    loops separate correctly at pinch vertices.
    """
    f = next_halfedge(boundary)
    twin = halfedges[f]
    while (twin >= 0).any():
        moving = twin >= 0
        f[moving] = next_halfedge(twin[moving])
        twin = halfedges[f]
    return np.searchsorted(boundary, f)  # boundary is increasing and holds every f


def _cycle_labels(successor: np.ndarray) -> np.ndarray:
    """Label each element of a permutation with the smallest index of its cycle."""
    label = np.arange(len(successor))
    jump = successor.copy()
    for _ in range(max(1, int(np.ceil(np.log2(max(len(successor), 2)))) + 1)):
        label = np.minimum(label, label[jump])
        jump = jump[jump]
    return label


def _segments_touching(points: np.ndarray, seg: np.ndarray) -> np.ndarray:
    """Pairs of segments (by row of ``seg``) that meet anywhere but a shared endpoint.

    Candidates come from overlapping x-ranges (sorted sweep), and every
    candidate is decided with exact orientation tests.
    """
    p, q = points[seg[:, 0]], points[seg[:, 1]]
    xmin, xmax = np.minimum(p[:, 0], q[:, 0]), np.maximum(p[:, 0], q[:, 0])
    ymin, ymax = np.minimum(p[:, 1], q[:, 1]), np.maximum(p[:, 1], q[:, 1])
    order = np.argsort(xmin, kind="stable")
    sorted_xmin = xmin[order]
    reach = np.searchsorted(sorted_xmin, xmax[order], side="right")
    counts = reach - np.arange(len(order)) - 1
    found = []
    chunk = SEGMENT_PAIRS_PER_BLOCK
    starts = np.r_[0, np.cumsum(counts)]
    # Process in chunks of candidate pairs to bound memory.
    row = 0
    while row < len(order):
        end = int(np.searchsorted(starts, starts[row] + chunk, side="right"))
        end = max(end, row + 1)
        rows = np.arange(row, min(end, len(order)))
        c = counts[rows]
        i_sorted = np.repeat(rows, c)
        offsets = np.arange(c.sum()) - np.repeat(np.cumsum(c) - c, c)
        j_sorted = i_sorted + 1 + offsets
        i, j = order[i_sorted], order[j_sorted]
        keep = (ymin[i] <= ymax[j]) & (ymin[j] <= ymax[i])
        i, j = i[keep], j[keep]
        if len(i):
            found.append(_decide_touching(points, seg, i, j))
        row = min(end, len(order))
    return np.concatenate(found) if found else np.zeros((0, 2), dtype=np.int64)


def _on_closed_segment(points, a, b, c, o):
    """c lies on segment ab, given orient(a, b, c) == o (exact comparisons only)."""
    pa, pb, pc = points[a], points[b], points[c]
    within = (np.minimum(pa, pb) <= pc).all(axis=1) & (pc <= np.maximum(pa, pb)).all(axis=1)
    return (o == 0) & within


def _decide_touching(points, seg, i, j):
    a, b, c, d = seg[i, 0], seg[i, 1], seg[j, 0], seg[j, 1]
    pa, pb, pc, pd = points[a], points[b], points[c], points[d]
    o1, o2 = orient2d(pa, pb, pc), orient2d(pa, pb, pd)
    o3, o4 = orient2d(pc, pd, pa), orient2d(pc, pd, pb)
    proper = (o1 * o2 < 0) & (o3 * o4 < 0)
    # A segment's endpoint on the other segment; a shared endpoint is allowed,
    # so only count an endpoint that is not one of the other segment's vertices.
    c_on = _on_closed_segment(points, a, b, c, o1) & (c != a) & (c != b)
    d_on = _on_closed_segment(points, a, b, d, o2) & (d != a) & (d != b)
    a_on = _on_closed_segment(points, c, d, a, o3) & (a != c) & (a != d)
    b_on = _on_closed_segment(points, c, d, b, o4) & (b != c) & (b != d)
    hit = proper | c_on | d_on | a_on | b_on
    return np.stack([i[hit], j[hit]], axis=1)


def _winding_left_of(points: np.ndarray, seg: np.ndarray, e: int) -> int:
    """Winding number of all boundary segments just left of segment ``e``.

    Exact: the midpoint of ``e`` is represented by doubling every coordinate,
    and the ray-crossing rule is evaluated in rationals.
    """
    a, b = points[seg[e, 0]], points[seg[e, 1]]
    px, py = Fraction(a[0]) + Fraction(b[0]), Fraction(a[1]) + Fraction(b[1])
    others = np.delete(np.arange(len(seg)), e)
    u, v = points[seg[others, 0]], points[seg[others, 1]]
    # Only segments whose y-range straddles the ray can cross it.
    two_py = float(a[1]) + float(b[1])  # a rounded prefilter, widened below
    lo, hi = np.minimum(u[:, 1], v[:, 1]) * 2, np.maximum(u[:, 1], v[:, 1]) * 2
    slack = abs(two_py) * 1e-12 + 1e-300
    two_px = float(a[0]) + float(b[0])
    right = np.maximum(u[:, 0], v[:, 0]) * 2 >= two_px - (abs(two_px) * 1e-12 + 1e-300)
    near = (lo <= two_py + slack) & (hi >= two_py - slack) & right
    w = 1 if b[1] > a[1] else 0  # segment e itself, for a point just left of it
    # The half-open rule below places the test point infinitesimally above the
    # ray's line. Left of a leftward horizontal edge is below it: mirror the rule.
    below = b[1] == a[1] and b[0] < a[0]
    for (ux, uy), (vx, vy) in zip(u[near].tolist(), v[near].tolist()):
        fux, fuy, fvx, fvy = 2 * Fraction(ux), 2 * Fraction(uy), 2 * Fraction(vx), 2 * Fraction(vy)
        cross = (fvx - fux) * (py - fuy) - (fvy - fuy) * (px - fux)
        up = (fuy < py <= fvy) if below else (fuy <= py < fvy)
        down = (fvy < py <= fuy) if below else (fvy <= py < fuy)
        if up and cross > 0:
            w += 1
        elif down and cross < 0:
            w -= 1
    return w


_NO_EDGES = np.zeros((0, 2), dtype=np.int64)


def validate(
    points: np.ndarray,
    triangles: np.ndarray,
    *,
    merge_duplicates: bool = False,
    copy: bool = True,
    signs: bool = True,
    parts: int | None = None,
) -> Validation:
    """Check that ``triangles`` triangulate a planar domain on ``points``.

    Parameters
    ----------
    points : ndarray of float64, shape (n, 2)
    triangles : ndarray of int, shape (m, 3)
        Either orientation; clockwise triangles are reoriented (a warning).
        Never written into.
    merge_duplicates : bool
        Weld vertices with identical coordinates to the lowest-numbered one
        instead of reporting them as an error.
    copy : bool, default True
        Give the mesh triangles of its own, which the caller may then change
        (repair flips them in place). With False the mesh may share
        ``triangles`` when they are already int64 (a read-only check saves a
        copy of 24 bytes per triangle).
    signs : bool, default True
        With False, the compiled pass skips the in-circle signs
        (``halfedge_signs`` stays None), for a caller that may not need them.
    parts : int, optional
        Threads for the compiled pass (:func:`delcheck._fastcheck.check_arrays`;
        by default the engine's policy, :func:`delcheck.engine.threads`). The
        result does not depend on it.

    Returns
    -------
    Validation
        ``mesh`` is None when an error finding makes the input unusable.
    """
    points = points_array(points)
    triangles = triangles_array(triangles)
    n, m = len(points), len(triangles)
    findings: list[Finding] = []
    result = Validation(mesh=None, findings=findings, vertex_map=np.arange(n))

    fast = fast_kernels(m)
    if fast is not None:
        # One compiled pass copies the triangles and flags what the numpy passes
        # below test (they run only to explain a flag), and marks used vertices.
        triangles, scan, used = fast.scan_arrays(points, triangles, copy=copy)
    else:
        triangles, scan, used = triangles.astype(np.int64, copy=copy), None, None
    remapped = False  # the triangles are no longer the scanned ones
    # Below, `fast is None` means "not scanned": every numpy pass runs.

    bad = (
        np.flatnonzero(~np.isfinite(points).all(axis=1))
        if fast is None or scan & fast.NONFINITE
        else np.zeros(0, dtype=np.int64)
    )
    if len(bad):
        findings.append(nonfinite_finding(bad))
    if m == 0:
        findings.append(no_triangles_finding())
        return result
    if fast is None:
        in_range = triangles.min() >= 0 and triangles.max() < n  # two quick passes before the details
    else:
        in_range = not scan & fast.OUT_OF_RANGE
    out = np.zeros(0, dtype=np.int64) if in_range else np.flatnonzero(((triangles < 0) | (triangles >= n)).any(axis=1))
    if len(out):
        findings.append(out_of_range_finding(out, n))
    if findings:
        return result

    if merge_duplicates:
        vertex_map = duplicate_groups(points)
        merged = np.flatnonzero(vertex_map != np.arange(n))
        if len(merged):
            findings.append(merged_finding(merged))
            triangles, remapped = vertex_map[triangles], True
        result.vertex_map = vertex_map
    if fast is None or remapped or scan & fast.REPEATED:
        repeated = np.flatnonzero(
            (triangles[:, 0] == triangles[:, 1])
            | (triangles[:, 1] == triangles[:, 2])
            | (triangles[:, 0] == triangles[:, 2])
        )
    else:
        repeated = np.zeros(0, dtype=np.int64)
    if len(repeated):
        findings.append(repeated_index_finding(repeated))
        return result
    copies = False  # some unused vertices repeat another vertex (see _stand_ins)
    if not merge_duplicates:
        groups = duplicate_groups(points)
        if not np.array_equal(groups, np.arange(n)):
            if used is None:
                used = np.zeros(n, dtype=bool)
                used[triangles.reshape(-1)] = True
            vertex_map, pinched = _stand_ins(groups, used)
            if len(pinched):
                findings.append(pinched_finding(pinched))
                return result
            copy_ids = np.flatnonzero(vertex_map != np.arange(n))
            result.vertex_map, copies = vertex_map, True
            result.duplicates = np.stack([copy_ids, vertex_map[copy_ids]], axis=1)
            findings.append(copies_finding(result.duplicates))

    if parts is None:
        parts = threads(m)
    halfedges = None
    if fast is not None:
        # One compiled pass; it stops early (halfedges None) on anything to report.
        orientation, halfedges, result.halfedge_signs = fast.check_arrays(
            points, triangles, incircle=signs, parts=parts, plain=None if scan is None else bool(scan & fast.PLAIN)
        )
        undecided = np.flatnonzero(orientation == fast.UNDECIDED)
        if len(undecided):
            t = triangles[undecided]
            orientation[undecided] = orient2d(points[t[:, 0]], points[t[:, 1]], points[t[:, 2]])
    else:
        orientation = orient2d(points[triangles[:, 0]], points[triangles[:, 1]], points[triangles[:, 2]])
    flat = np.flatnonzero(orientation == 0)
    if len(flat):
        findings.append(zero_area_finding(flat))
        return result
    clockwise = np.flatnonzero(orientation < 0)
    if len(clockwise):
        if not (copy or remapped):  # else they are this call's own copy already
            triangles = triangles.copy()
        triangles[clockwise, 1], triangles[clockwise, 2] = triangles[clockwise, 2], triangles[clockwise, 1].copy()
        findings.append(reoriented_finding(clockwise))

    if halfedges is None and fast is not None:
        halfedges = fast.pair_halfedges_fast(triangles, n, parts=parts)
    # The numpy path also explains a failure (non-manifold or folded edges).
    pairing = (
        HalfedgePairing(halfedges, _NO_EDGES, _NO_EDGES) if halfedges is not None else pair_halfedges(triangles, n)
    )
    if len(pairing.non_manifold):
        findings.append(
            non_manifold_finding(pairing.non_manifold, _triangles_with_edges(triangles, pairing.non_manifold))
        )
    if len(pairing.same_side):
        findings.append(folded_finding(pairing.same_side, _triangles_with_edges(triangles, pairing.same_side)))
    if findings and findings[-1].severity == ERROR:
        return result

    mesh = Mesh(points, triangles, pairing.halfedges)
    if scan is None and not copies or remapped:  # (copies: marked above)
        used = np.zeros(n, dtype=bool)
        used[triangles.reshape(-1)] = True
    # (else the scan marked them: reorienting keeps each triangle's vertices)
    if remapped or copies:
        representative = result.vertex_map == np.arange(n)
        result.unused_points = np.flatnonzero(~used & representative)
        point_ids = np.flatnonzero(representative)
    else:  # vertex_map is the identity: every vertex stands for itself
        result.unused_points = np.flatnonzero(~used)
        point_ids = None

    overlap, is_hull = _check_boundary(mesh, point_ids, all_used=not len(result.unused_points))
    if overlap is not None:
        findings.append(overlap)
        return result
    result.boundary_is_convex_hull = is_hull
    result.mesh = mesh
    return result


def _check_boundary(mesh: Mesh, point_ids: np.ndarray | None, all_used: bool = False) -> tuple[Finding | None, bool]:
    """The global overlap test and the convex-hull test, from the boundary loops.

    Parameters
    ----------
    mesh : Mesh
        Counter-clockwise triangles whose interior edges are paired in
        opposite directions.
    point_ids : ndarray of int64 or None
        Increasing ids of the points whose convex hull the boundary is
        compared with; None for all of them.
    all_used : bool, default False
        Every point of ``point_ids`` is a vertex of some triangle. Then a
        boundary that is one convex loop winding once is the hull, and the
        hull is not computed.

    Returns
    -------
    overlap : Finding or None
        The ``overlapping_triangles`` error, if any.
    is_hull : bool
        The covered region is the convex hull of the points of ``point_ids``.
    """
    points, halfedges, tris = mesh.points, mesh.halfedges, mesh.triangles.reshape(-1)
    boundary = np.flatnonzero(halfedges < 0)
    seg = np.stack([tris[boundary], tris[next_halfedge(boundary)]], axis=1)
    successor = _boundary_successor(halfedges, boundary)
    return check_boundary_loops(
        points,
        seg,
        successor,
        boundary // 3,
        lambda loop_vertices: bool(np.isin(_hull_of(points, point_ids), loop_vertices).all()),
        all_used=all_used,
    )


def check_boundary_loops(
    points: np.ndarray,
    seg: np.ndarray,
    successor: np.ndarray,
    triangle_of: np.ndarray,
    hull_on_loop: Callable[[np.ndarray], bool],
    *,
    all_used: bool = False,
    ids: np.ndarray | None = None,
) -> tuple[Finding | None, bool]:
    """:func:`_check_boundary` from the boundary alone: its segments, their successors and their triangles.

    Parameters
    ----------
    points : ndarray of float64, shape (p, 2)
        Coordinates of the vertices ``seg`` names.
    seg : ndarray of int64, shape (b, 2)
        The boundary half-edges ``(start, end)``, in increasing half-edge id.
    successor : ndarray of int64, shape (b,)
        Row of the boundary half-edge that follows each one (:func:`_boundary_successor`).
    triangle_of : ndarray of int64, shape (b,)
        The triangle of each boundary half-edge.
    hull_on_loop : callable
        ``hull_on_loop(loop_vertices)``: every corner of the points' convex hull is one of
        ``loop_vertices`` (ids as reported); called only when needed.
    all_used : bool, default False
        As for :func:`_check_boundary`.
    ids : ndarray of int64, optional
        The vertex id reported for each row of ``points`` (increasing; default: the row).

    Returns
    -------
    overlap, is_hull
        As for :func:`_check_boundary`.
    """
    named = (lambda v: v) if ids is None else (lambda v: ids[v])
    labels = _cycle_labels(successor)
    loops = np.flatnonzero(labels == np.arange(len(labels)))  # each loop's smallest index, increasing

    if len(loops) == 1:
        a, b, c = seg[:, 0], seg[:, 1], seg[successor, 1]
        turn = orient2d(points[a], points[b], points[c])
        with np.errstate(over="ignore"):  # beyond half the largest float: +-inf, same sign
            d = points[b] - points[a]  # the sign of a float difference is exact
        forward = (np.sign(d) == np.sign(d[successor])).all(axis=1)
        convex = ((turn > 0) | ((turn == 0) & forward)).all()
        # With only left turns, the direction angle increases monotonically; the
        # loop winds once when the direction enters the upper half-plane once.
        upper = (d[:, 1] > 0) | ((d[:, 1] == 0) & (d[:, 0] > 0))
        turns_up = int(np.count_nonzero(upper[successor] & ~upper))
        # Such a loop bounds a convex polygon that the triangles cover exactly
        # once (the winding identity above), so each triangle's vertices lie in
        # it. When every point is one of them, the points' hull is the polygon,
        # whose corners are loop vertices: the hull test can only pass.
        if convex and turns_up == 1 and (all_used or hull_on_loop(named(seg[:, 0]))):
            return None, True

    touching = _segments_touching(points, seg)
    if len(touching):
        edges = np.sort(named(seg[touching.reshape(-1)]), axis=1)
        return Finding.make(
            "overlapping_triangles",
            ERROR,
            f"{len(touching)} pairs of boundary edges cross or touch (the triangles overlap): "
            + _edges_text(edges[::2]),
            vertices=np.unique(edges),
            triangles=np.unique(triangle_of[touching.reshape(-1)]),
            count=len(touching),
        ), False
    # The winding number is constant along the left side of a chain of boundary
    # edges, up to a vertex where several boundary loops (or passes of one loop)
    # meet: there loops may cross. So test one edge of each loop, and every edge
    # leaving such a pinch vertex.
    leaving = np.bincount(seg[:, 0], minlength=len(points))
    pinch_edges = np.flatnonzero(leaving[seg[:, 0]] > 1)
    for e in np.unique(np.r_[loops, pinch_edges]):
        w = _winding_left_of(points, seg, int(e))
        if w != 1:
            members = np.flatnonzero(labels == labels[e])
            return Finding.make(
                "overlapping_triangles",
                ERROR,
                f"the triangles left of boundary edge ({int(named(seg[e, 0]))}, {int(named(seg[e, 1]))}) are covered "
                f"{w} times: the triangles overlap",
                vertices=np.unique(named(seg[members])),
                triangles=np.unique(triangle_of[members]),
            ), False
    return None, False


def _hull_of(points: np.ndarray, point_ids: np.ndarray | None) -> np.ndarray:
    """:func:`convex_hull` of the points ``point_ids`` (increasing; None: all), as ids of ``points``."""
    # All of them means every point, in order (no copy).
    if point_ids is None or len(point_ids) == len(points):
        return convex_hull(points)
    return point_ids[convex_hull(points[point_ids])]


def is_valid(points: np.ndarray, triangles: np.ndarray) -> bool:
    """True when ``triangles`` are a valid triangulation of a planar domain on ``points``.

    >>> import numpy as np
    >>> is_valid(np.array([[0.0, 0], [1, 0], [0, 1]]), np.array([[0, 1, 2]]))
    True
    """
    return validate(points, triangles).valid


def is_valid_reason(points: np.ndarray, triangles: np.ndarray) -> str:
    """``"Valid"``, or the message of the first error that makes the input invalid.

    >>> import numpy as np
    >>> is_valid_reason(np.array([[0.0, 0], [1, 0], [2, 0]]), np.array([[0, 1, 2]]))
    'zero_area_triangles: 1 triangles have zero area (collinear vertices)'
    """
    for f in validate(points, triangles).findings:
        if f.severity == ERROR:
            return f"{f.code}: {f.message}"
    return "Valid"
