"""The seed paper's method, Algorithms 1 and 2 as printed: ``verify_paper``.

Mukunthan and Sairam, *Delaunay Edge Detection using Modified Star Formation
in Two Dimensional Data*, detect the "Delaunay edges" at a vertex ``S_p`` in
two steps. This module implements them as printed, with the readings chosen
for the garbled or ambiguous lines documented below and in ``docs/paper.md``.
It is a *second method*, for comparison with the exact local test of
:func:`delcheck.check.verify`; it is not what delcheck's verdict rests on.

**Algorithm 1** (the candidate set). With ``y_min`` and ``y_max`` the points
of least and greatest y coordinate (the lowest-numbered one on a tie),
``r = max(|y_min - S_p|, |y_max - S_p|) / 2`` and ``S'`` is every point of S
with ``|S_p - S_i| <= r`` (``S_p`` itself excluded: a zero-length edge is no
edge). That is ``radius="printed"``, the default; the prose of section 3.1
uses the distance itself as the radius (``radius="prose"``), and
``radius="all"`` takes ``S' = S`` (no radius).

**Algorithm 2, step 2**, printed ``|S'_i - S'_j| >= |S_p - S'_j|`` with
``S'_j`` the midpoint of ``S_p`` and the j-th point, for all ``j != i``. Two
readings (``step2=``):

- ``"gabriel"`` (the default): keep ``S'_i`` when no other candidate lies
  strictly inside the circle with diameter ``S_p S'_i`` (the midpoint is that
  of ``S_p`` and ``S'_i``). That is the *Gabriel condition* of the edge
  ``S_p S'_i``, and what the paper's stated aim needs.
- ``"printed"``: the formula as printed, keep ``S'_i`` when it is strictly
  inside no circle with diameter ``S_p S'_j``, ``j != i``. It keeps the
  candidates extreme in their own direction, and drops near neighbours.

With ``M`` the midpoint of ``a b``, ``|c - M| >= |a - M|`` has the sign of
``(a - c) . (b - c) >= 0`` (the angle at ``c`` is not obtuse); both readings
are that one exact predicate, :func:`delcheck.predicates.indiametral`, with
the roles of ``S'_i`` and ``S'_j`` exchanged.

**Algorithm 2, step 3**. The kept points are put in counter-clockwise angular
order around ``S_p`` and each ``S_k`` is removed when its cyclic neighbour
``S_{k-1}`` or ``S_{k+1}`` lies inside *or on* (the printed ``<=``) the
circle with diameter ``S_p S_k``. The neighbours are those of the list after
step 2 (all removals at once); for ``k = 1`` the printed ``S_k`` is read as
``S_{|S_t|}``, since ``|S_m - S_k| = r`` always and would remove every first
point. After the Gabriel step 2 only the equality can fire: step 3 removes an
edge whose diametral circle passes through an angular neighbour (a right
angle there, as on the diagonals of a grid).

**The abstract's hull rule** (``hull="excluded"``; the default ``"tested"``
is the algorithms as printed, which never mention the hull): "That star
should not have any convex hull point". Points on the boundary of the convex
hull of S are removed from every ``S_t`` and are not selected as ``S_p``;
they stay in ``S'``, where they still block. A mesh edge at a hull point then
gets no verdict: it is not tested.

**Section 4's neighbour step** (:func:`neighbour_step`, the paper's Figure
3): Algorithms 1 and 2 at the far ends of ``S_p``'s Delaunay edges; the
edges returned there that the mesh lacks are the "corrected Delaunay edges".

**The verdict on a mesh**. The result ``S_t`` of vertex ``v`` is the set of
"Delaunay edges at v". A mesh edge ``(v, w)`` is *flagged* (reported as
non-Delaunay) when ``w`` is not in ``S_t(v)`` *and* ``v`` is not in
``S_t(w)``: one endpoint returning it is enough. The two may differ because
``r`` depends on ``S_p`` and step 3 on the angular order around it. Boundary
edges are tested too (the paper does not exempt them). The report's
``delaunay`` is then, as for :func:`delcheck.check.verify`: no flagged edge,
no unused point, and the boundary is the convex hull.

What the default readings decide, in known terms (see ``docs/paper.md``): a flagged edge is
exactly an edge that is not Gabriel (non-strictly), plus edges lost to the
radius or to step 3's ties. Every Gabriel edge is Delaunay, so an interior
edge the exact test rejects is always flagged here (no false negatives), but
Delaunay edges opposite an obtuse angle are flagged too (false positives).
A point that blocks the edge ``S_p S_i`` is closer to ``S_p`` than ``S_i``,
so the radius never hides a blocker: it can only lose edges.

**Exactness**. Every decision is the sign of a degree-2 polynomial of the
coordinates, from :mod:`delcheck.predicates` (a float filter with an error
bound, then integers where it cannot decide): :func:`~delcheck.predicates.indiametral`
for steps 2 and 3, :func:`~delcheck.predicates.compare_lengths` for the
radius, :func:`~delcheck.predicates.orient2d_scalar` for the angular order
and :func:`~delcheck.predicates.orient2d` for the hull points. Floats are
used only to pick which candidates to test first, which does not change any
result.

**Cost**. Algorithm 1 scans every point for every vertex: O(n) per vertex,
O(n^2) in all, with ``|S'|`` typically a large fraction of n. Step 2 is
O(|S'|^2) per vertex as printed; here each candidate is first tested against
the 12 candidates nearest ``S_p`` (Gabriel reading) or farthest from it
(printed reading), which block nearly every candidate that is blocked, and
only the survivors against all of ``S'``, so a vertex costs
O(|S'|) and a mesh O(n^2) time with O(n) memory: a fraction of a second for
a thousand points, tens of seconds beyond ten thousand. Fine for meshes up
to a few thousand points; use :func:`delcheck.check.verify` for anything
larger.

On the unit square split along a diagonal (exactly cocircular, so Delaunay),
the printed radius is half the diagonal, shorter than every side: ``S'`` is
empty and every edge is flagged. With the radius of the prose, only step 3's
``<=`` remains, and it rejects the diagonal, whose circle passes through the
two other corners:

>>> import numpy as np
>>> square = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])
>>> tris = np.array([[0, 1, 2], [0, 2, 3]])
>>> r = verify_paper(square, tris)
>>> r.delaunay, [e["edge"] for e in r.non_delaunay_edges], r.findings[-1].code
(False, [[0, 1], [0, 2], [0, 3], [1, 2], [2, 3]], 'method_paper')
>>> [e["edge"] for e in verify_paper(square, tris, radius="prose").non_delaunay_edges]
[[0, 2]]
>>> kite = np.array([[0.0, 0.0], [4.0, -1.0], [8.0, 0.0], [4.0, 1.0]])
>>> [e["edge"] for e in verify_paper(kite, tris, radius="all").non_delaunay_edges]
[[0, 2]]
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from functools import cmp_to_key

import numpy as np

from ._star import angle_deg
from .check import edge_midpoints, record_coverage
from .findings import ERROR, INFO, WARNING, Finding
from .mesh import next_halfedge, prev_halfedge
from .predicates import compare_lengths, indiametral, indiametral_scalar, orient2d, orient2d_scalar
from .report import Report
from .validity import convex_hull, validate

__all__ = [
    "verify_paper",
    "verify_paper_file",
    "paper_star",
    "paper_stars",
    "neighbour_step",
    "inspect_paper_star",
    "inspect_paper_star_file",
    "PaperStar",
    "NeighbourStep",
    "METHOD_CODE",
    "RADII",
    "STEP2",
    "HULL",
]

METHOD_CODE = "method_paper"

# Phase one of step 2 tests every candidate against this many candidates: the
# nearest to S_p (Gabriel reading) or the farthest (printed reading), which
# block nearly every candidate that is blocked at all.
_PHASE_ONE = 12


# ---------------------------------------------------------------------------
# exact orders and tests (every sign from delcheck.predicates)


def _blocked(pts: np.ndarray, p: int, rows: np.ndarray, cols: np.ndarray, step2: str) -> np.ndarray:
    """For each candidate ``i`` of ``rows``: is it blocked by a candidate ``j`` of ``cols``?

    ``"gabriel"``: ``j`` strictly inside the circle with diameter ``S_p S'_i``.
    ``"printed"``: ``i`` strictly inside the circle with diameter ``S_p S'_j``,
    the printed ``|S'_i - S'_j| < |S_p - S'_j|`` with ``S'_j`` the midpoint
    of ``S_p`` and the j-th point. Exact (:func:`~delcheck.predicates.indiametral`).
    """
    P, I, J = pts[p], pts[rows][:, None, :], pts[cols][None, :, :]
    inside = indiametral(P, I, J) if step2 == "gabriel" else indiametral(P, J, I)
    return ((inside > 0) & (rows[:, None] != cols[None, :])).any(axis=1)


def _angular_order(pts: np.ndarray, p: int, ids: np.ndarray) -> np.ndarray:
    """``ids`` sorted counter-clockwise around ``p`` from the direction +x (exact)."""
    px, py = float(pts[p, 0]), float(pts[p, 1])

    def half(k):  # 0: angle in [0, pi), 1: [pi, 2 pi); compared, not subtracted (no overflow)
        x, y = float(pts[k, 0]), float(pts[k, 1])
        return 0 if (y > py or (y == py and x > px)) else 1

    def compare(a, b):
        ha, hb = half(a), half(b)
        if ha != hb:
            return ha - hb
        return -orient2d_scalar(px, py, float(pts[a, 0]), float(pts[a, 1]), float(pts[b, 0]), float(pts[b, 1]))

    return np.array(sorted(ids.tolist(), key=cmp_to_key(compare)), dtype=np.int64)


def _hull_points(pts: np.ndarray, ids: np.ndarray) -> np.ndarray:
    """The points of ``ids`` on the boundary of their convex hull (corners and points on
    its edges), as a boolean mask over ``pts`` (exact)."""
    mask = np.zeros(len(pts), dtype=bool)
    corners = ids[convex_hull(pts[ids])]
    mask[corners] = True
    if len(corners) >= 2:
        # A point of S on the line of a hull edge lies on that edge (the hull is on one side).
        a, b = pts[corners], pts[np.roll(corners, -1)]
        on_line = orient2d(a[None, :, :], b[None, :, :], pts[ids][:, None, :]) == 0
        mask[ids[on_line.any(axis=1)]] = True
    return mask


# ---------------------------------------------------------------------------
# Algorithms 1 and 2


@dataclass(frozen=True)
class PaperStar:
    """One vertex's run of Algorithms 1 and 2.

    Attributes
    ----------
    vertex : int
        ``S_p``.
    radius : float
        ``r`` of Algorithm 1 step 4, in floating point (for display; the
        membership test itself is exact); inf for ``radius="all"``.
    candidates : ndarray of int64
        ``S'``: the points within ``r`` of ``S_p`` (``S_p`` excluded), ascending.
    after_step2 : ndarray of int64
        The candidates kept by step 2, counter-clockwise around ``S_p``.
    after_step3 : ndarray of int64
        Those kept by step 3 too, counter-clockwise.
    star : ndarray of int64
        ``S_t``, the paper's "Delaunay edges" at ``S_p``, counter-clockwise:
        ``after_step3``, less the convex-hull points under ``hull="excluded"``
        (all of it when ``S_p`` is one).
    step2 : str
        The reading of step 2 (``"gabriel"`` or ``"printed"``).
    hull_point : bool
        ``S_p`` is on the boundary of the convex hull of S (always False
        unless ``hull="excluded"``, where it is computed).
    """

    vertex: int
    radius: float
    candidates: np.ndarray
    after_step2: np.ndarray
    after_step3: np.ndarray
    star: np.ndarray
    step2: str = "gabriel"
    hull_point: bool = False


RADII = ("printed", "prose", "all")
STEP2 = ("gabriel", "printed")
HULL = ("tested", "excluded")


def _choice(name: str, value: str, allowed: tuple) -> None:
    if value not in allowed:
        raise ValueError(f"{name} must be one of {allowed}, not {value!r}")


class _Context:
    """What every vertex's run shares: S, its y-extreme points, the readings."""

    def __init__(self, points, active, radius: str, step2: str = "gabriel", hull: str = "tested"):
        _choice("radius", radius, RADII)
        _choice("step2", step2, STEP2)
        _choice("hull", hull, HULL)
        self.pts = np.asarray(points, dtype=np.float64)
        if self.pts.ndim != 2 or self.pts.shape[1] != 2:
            raise ValueError("points must have shape (n, 2)")
        self.active = np.arange(len(self.pts)) if active is None else np.asarray(active, dtype=np.int64)
        y = self.pts[self.active, 1]
        # Steps 1-2: the extreme points of least and greatest y (lowest id on a tie).
        self.ymin, self.ymax = int(self.active[np.argmin(y)]), int(self.active[np.argmax(y)])
        self.radius, self.step2, self.hull = radius, step2, hull
        self.hull_mask = (
            _hull_points(self.pts, self.active) if hull == "excluded" else np.zeros(len(self.pts), dtype=bool)
        )


def _star(ctx: _Context, p: int) -> PaperStar:
    pts, ids = ctx.pts, ctx.active
    # Algorithm 1, steps 4-5: r = max(|y_min - S_p|, |y_max - S_p|) / 2 ("printed")
    # or without the halving ("prose"); S' = the points with |S_p - S_i| <= r,
    # that is 4 |S_p - S_i|^2 <= |S_p - far|^2 for one of the two far points.
    # Beyond half the largest float a difference overflows to inf: d2 then only
    # orders the candidates, and compare_lengths decides exactly.
    with np.errstate(all="ignore"):
        diffs = pts[ids] - pts[p]
        d2 = diffs[:, 0] ** 2 + diffs[:, 1] ** 2
    far_dist = max(_distance(pts[ctx.ymin], pts[p]), _distance(pts[ctx.ymax], pts[p]))
    if ctx.radius == "all":
        inside = np.ones(len(ids), dtype=bool)
        radius = float("inf")
    else:
        weight = 4.0 if ctx.radius == "printed" else 1.0
        radius = far_dist / 2 if ctx.radius == "printed" else far_dist
        # The farther of the two extreme points (exactly), then one test of every point.
        far = ctx.ymin if compare_lengths(pts[ctx.ymin], pts[p], pts[ctx.ymax], pts[p]) >= 0 else ctx.ymax
        inside = compare_lengths(pts[ids], pts[p], pts[far], pts[p], weight=weight) <= 0
    inside &= ids != p
    cand = ids[inside]
    empty = np.zeros(0, dtype=np.int64)
    hull_point = bool(ctx.hull_mask[p])
    if len(cand) == 0:
        return PaperStar(int(p), radius, empty, empty, empty, empty, ctx.step2, hull_point)

    # Algorithm 2, step 2. Each candidate is tested against a few likely
    # blockers first, then the survivors against every candidate; exact
    # either way, the order only saves work.
    order = np.argsort(d2[inside], kind="stable")
    first = order[:_PHASE_ONE] if ctx.step2 == "gabriel" else order[::-1][:_PHASE_ONE]
    alive = cand[~_blocked(pts, p, cand, cand[first], ctx.step2)]
    if len(alive):
        alive = alive[~_blocked(pts, p, alive, cand, ctx.step2)]
    kept = _angular_order(pts, p, alive)

    # Step 3: the printed "<=" against the cyclic angular neighbours, all at once:
    # S_k goes when a neighbour is inside or on the circle with diameter S_p S_k.
    k = len(kept)
    keep = np.ones(k, dtype=bool)
    if k >= 2:
        px, py = float(pts[p, 0]), float(pts[p, 1])
        for idx in range(k):
            sx, sy = float(pts[kept[idx], 0]), float(pts[kept[idx], 1])
            for nb in {int(kept[idx - 1]), int(kept[(idx + 1) % k])}:
                if indiametral_scalar(px, py, sx, sy, float(pts[nb, 0]), float(pts[nb, 1])) >= 0:
                    keep[idx] = False
                    break
    after3 = kept[keep]
    # The abstract's hull rule: no convex-hull point in a star, none selected as S_p.
    star = empty if hull_point else after3[~ctx.hull_mask[after3]]
    return PaperStar(int(p), radius, np.sort(cand).astype(np.int64), kept, after3, star, ctx.step2, hull_point)


def paper_star(
    points: np.ndarray,
    vertex: int,
    *,
    active: np.ndarray | None = None,
    radius: str = "printed",
    step2: str = "gabriel",
    hull: str = "tested",
) -> PaperStar:
    """Run Algorithms 1 and 2 of the paper for one vertex ``S_p``.

    Parameters
    ----------
    points : array_like of float64, shape (n, 2)
        The point set S.
    vertex : int
        ``S_p``.
    active : array_like of int, optional
        The ids that make up S (default: every point), e.g. without merged
        duplicates.
    radius : {"printed", "prose", "all"}
        ``"printed"``: Algorithm 1 step 4 as printed,
        ``r = max(|y_min - S_p|, |y_max - S_p|) / 2``. ``"prose"``: the same
        without the halving, as section 3.1 describes it ("Euclidean distance
        between S_p and extreme point of Y co-ordinate ... act as a radius").
        ``"all"``: no radius, ``S' = S`` (the Gabriel test alone).
    step2 : {"gabriel", "printed"}
        ``"gabriel"``: keep ``S'_i`` when no other candidate is strictly
        inside the circle with diameter ``S_p S'_i`` (the midpoint of ``S_p``
        and ``S'_i``). ``"printed"``: Algorithm 2 step 2 as printed, keep
        ``S'_i`` when ``|S'_i - S'_j| >= |S_p - S'_j|`` for every ``j != i``,
        ``S'_j`` the midpoint of ``S_p`` and the j-th candidate: ``S'_i`` is
        inside no other candidate's circle with diameter ``S_p S'_j``.
    hull : {"tested", "excluded"}
        ``"excluded"``: the abstract's rule, "That star should not have any
        convex hull point": points on the boundary of the convex hull of S
        are removed from ``S_t``, and a hull point's own ``S_t`` is empty (it
        is not selected). They stay in ``S'`` (they still block in step 2).

    Returns
    -------
    PaperStar

    Examples
    --------
    >>> import numpy as np
    >>> pts = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0], [0.5, 3.0]])
    >>> s = paper_star(pts, 0)
    >>> s.candidates.tolist(), s.after_step2.tolist(), s.star.tolist()
    ([1, 2, 3], [1, 2, 3], [1, 3])
    >>> paper_star(pts, 0, radius="all", step2="printed").after_step2.tolist()  # 4's circle holds 2 and 3
    [1, 4]
    """
    return _star(_Context(points, active, radius, step2, hull), int(vertex))


def paper_stars(
    points: np.ndarray,
    vertices=None,
    *,
    active: np.ndarray | None = None,
    radius: str = "printed",
    step2: str = "gabriel",
    hull: str = "tested",
) -> dict[int, PaperStar]:
    """:func:`paper_star` of many vertices (default: all of ``active``), by vertex id."""
    ctx = _Context(points, active, radius, step2, hull)
    vertices = ctx.active if vertices is None else np.asarray(vertices, dtype=np.int64)
    return {int(v): _star(ctx, int(v)) for v in vertices}


@dataclass(frozen=True)
class NeighbourStep:
    """Section 4's step after Figure 2, at one vertex ``S_p`` (the paper's Figure 3).

    Attributes
    ----------
    vertex : int
        ``S_p``.
    star : PaperStar
        Algorithms 1 and 2 at ``S_p`` (Figure 2).
    removed : list of (int, int)
        The mesh edges at ``S_p`` that ``S_t(S_p)`` does not return, ``(lo, hi)``, sorted.
    neighbours : ndarray of int64
        ``S_t(S_p)``: the far ends of the Delaunay edges of ``S_p``, counter-clockwise.
    stars : dict of int to PaperStar
        Algorithms 1 and 2 at each neighbour.
    corrected : list of (int, int)
        The "corrected Delaunay edges": edges returned by ``S_p``'s or a
        neighbour's ``getStar`` that are not edges of the mesh, ``(lo, hi)``, sorted.
    """

    vertex: int
    star: PaperStar
    removed: list
    neighbours: np.ndarray
    stars: dict
    corrected: list


def neighbour_step(
    points: np.ndarray,
    triangles: np.ndarray,
    vertex: int,
    *,
    active: np.ndarray | None = None,
    radius: str = "printed",
    step2: str = "gabriel",
    hull: str = "tested",
) -> NeighbourStep:
    """Section 4's neighbour step: Algorithm 1 at the neighbours of ``S_p``'s Delaunay edges.

    The paper: "Figure 3 shows the result of verifying Delaunay edge
    (algorithm 1) for neighbouring vertices of Delaunay edges of S_p (from
    Figure 2)", captioned "Corrected Delaunay edge shown in red color". Read
    as: run Algorithms 1 and 2 at every vertex of ``S_t(S_p)``; the edges
    those runs (and ``S_p``'s own) return that the mesh lacks are the
    corrected edges. The paper does not say more; ``docs/paper.md`` lists
    what was chosen.

    Parameters
    ----------
    points : array_like of float64, shape (n, 2)
    triangles : array_like of int, shape (m, 3)
        A valid triangulation of (some of) the points; only its edges are used.
    vertex : int
        ``S_p``.
    active, radius, step2, hull
        As for :func:`paper_star`.

    Returns
    -------
    NeighbourStep

    Examples
    --------
    >>> import numpy as np
    >>> kite = np.array([[0.0, 0.0], [4.0, -1.0], [8.0, 0.0], [4.0, 1.0]])
    >>> step = neighbour_step(kite, np.array([[0, 1, 2], [0, 2, 3]]), 0, radius="all")
    >>> step.removed, step.neighbours.tolist(), step.corrected
    ([(0, 2)], [3, 1], [(1, 3)])
    """
    ctx = _Context(points, active, radius, step2, hull)
    tris = np.asarray(triangles, dtype=np.int64).reshape(-1, 3)
    pairs = np.sort(np.concatenate([tris[:, [0, 1]], tris[:, [1, 2]], tris[:, [2, 0]]]), axis=1)
    mesh_edges = {tuple(e) for e in np.unique(pairs, axis=0).tolist()}
    p = int(vertex)
    own = _star(ctx, p)
    returned = {(min(p, w), max(p, w)) for w in own.star.tolist()}
    removed = sorted(e for e in mesh_edges if p in e and e not in returned)
    stars = {int(w): _star(ctx, int(w)) for w in own.star.tolist()}
    found = set(returned)
    for w, s in stars.items():
        found |= {(min(w, x), max(w, x)) for x in s.star.tolist()}
    return NeighbourStep(p, own, removed, own.star, stars, sorted(found - mesh_edges))


# ---------------------------------------------------------------------------
# the method as a verifier


def _mesh_edges(mesh):
    """Every undirected edge once: (half-edge, lo, hi, opposite list, interior)."""
    flat = mesh.triangles.reshape(-1)
    ids = np.arange(len(flat))
    tw = mesh.halfedges
    first = (tw < 0) | (ids < tw)
    e = ids[first]
    a, b = flat[e], flat[next_halfedge(e)]
    c = flat[prev_halfedge(e)]
    interior = tw[e] >= 0
    d = np.where(interior, flat[prev_halfedge(np.where(interior, tw[e], 0))], -1)
    return e, np.minimum(a, b), np.maximum(a, b), c, d, interior


def _distance(p: np.ndarray, q: np.ndarray) -> float:
    """``|p - q|`` in floating point (display only); inf if it exceeds the largest float."""
    dx, dy = float(p[0]) - float(q[0]), float(p[1]) - float(q[1])  # Python floats: inf, never a warning
    if math.isinf(dx) or math.isinf(dy):
        return 2 * math.hypot(float(p[0]) / 2 - float(q[0]) / 2, float(p[1]) / 2 - float(q[1]) / 2)
    return math.hypot(dx, dy)


def verify_paper(
    points: np.ndarray,
    triangles: np.ndarray,
    *,
    file: str | None = None,
    projection: str = "2d",
    merge_duplicates: bool = False,
    radius: str = "printed",
    step2: str = "gabriel",
    hull: str = "tested",
) -> Report:
    """Check ``triangles`` with the seed paper's Algorithms 1 and 2.

    The same :class:`~delcheck.report.Report` as :func:`delcheck.check.verify`
    in ``mode="delaunay"``: validity findings first, then the method's
    findings, ending with an info finding ``method_paper``; the same exit
    codes. ``non_delaunay_edges`` are the mesh edges neither endpoint's
    ``S_t`` returns (see the module docstring), with the same keys: for a
    boundary edge ``opposite`` has its one opposite vertex, and
    ``angle_excess_deg`` is always the sum of the angles opposite the edge
    minus 180 degrees, so it is ``<= 0`` on the edges the exact test accepts.
    ``cocircular_edges`` is not computed by this method and stays 0. Under
    ``hull="excluded"`` an edge with an endpoint on the convex hull is not
    tested: never flagged, counted in the info finding ``paper_hull_rule``.

    Parameters
    ----------
    points : array_like of float64, shape (n, 2)
    triangles : array_like of int, shape (m, 3)
    file : str, optional
        Recorded in the report.
    projection : str
        Recorded in the report (``"2d"``, ``"planar"``, ``"height_field"``).
    merge_duplicates : bool
        As for :func:`delcheck.check.verify`; merged duplicates are not part of S.
    radius : {"printed", "prose", "all"}
        The reading of Algorithm 1's radius; see :func:`paper_star`. The
        default is the algorithm as printed.
    step2 : {"gabriel", "printed"}
        The reading of Algorithm 2's step 2; see :func:`paper_star`.
    hull : {"tested", "excluded"}
        ``"excluded"``: the abstract's hull rule; see :func:`paper_star`.

    Returns
    -------
    Report
    """
    _choice("radius", radius, RADII)
    _choice("step2", step2, STEP2)
    _choice("hull", hull, HULL)
    started = time.perf_counter()
    points = np.asarray(points, dtype=np.float64)
    if points.ndim != 2 or points.shape[1] != 2:
        raise ValueError("points must have shape (n, 2)")
    triangles = np.asarray(triangles).reshape(-1, 3)
    n = len(points)
    report = Report(file=file, points=n, triangles=len(triangles), mode="delaunay", projection=projection)
    if projection == "height_field":
        report.findings.append(
            Finding.make("height_field", INFO, "3D height field (terrain): checked in its xy projection")
        )
    validation = validate(points, triangles, merge_duplicates=merge_duplicates)
    report.findings.extend(validation.findings)
    marker = Finding.make(
        METHOD_CODE,
        INFO,
        f"checked with the seed paper's Algorithms 1 and 2 (radius {radius!r}, step 2 {step2!r}, "
        f"hull {hull!r}; not the exact empty-circle test): see docs/paper.md",
    )
    mesh = validation.mesh
    if mesh is None or any(f.severity == ERROR for f in report.findings):
        report.findings.append(marker)
        report.valid = False
        report.seconds = time.perf_counter() - started
        return report

    record_coverage(report, validation)

    pts = mesh.points
    active = np.flatnonzero(validation.vertex_map == np.arange(n))
    used = np.unique(mesh.triangles)
    ctx = _Context(pts, active, radius, step2, hull)
    returned = set()
    for v in used.tolist():
        for w in _star(ctx, int(v)).star.tolist():
            returned.add((min(v, w), max(v, w)))

    e, lo, hi, c, d, interior = _mesh_edges(mesh)
    report.interior_edges = int(np.count_nonzero(interior))
    mesh_keys = set(zip(lo.tolist(), hi.tolist()))
    # Under the hull rule an edge at a hull point gets no verdict: not tested.
    untested = ctx.hull_mask[lo] | ctx.hull_mask[hi]
    flagged = np.array([(u, w) not in returned for u, w in zip(lo.tolist(), hi.tolist())], dtype=bool) & ~untested
    idx = np.flatnonzero(flagged)
    idx = idx[np.lexsort((hi[idx], lo[idx]))]

    # The sum of the angles opposite each flagged edge, minus 180 degrees (one
    # angle for a boundary edge): > 0 exactly where the exact test rejects it.
    excess = angle_deg(pts, c[idx], lo[idx], hi[idx]) - 180.0
    inner = interior[idx]
    if inner.any():
        excess[inner] += angle_deg(pts, d[idx[inner]], lo[idx[inner]], hi[idx[inner]])
    rows = []
    locations = edge_midpoints(pts, lo[idx], hi[idx]).tolist()
    for k, x, loc in zip(idx.tolist(), excess.tolist(), locations):
        opp = sorted((int(c[k]), int(d[k]))) if interior[k] else [int(c[k])]
        rows.append({"edge": [int(lo[k]), int(hi[k])], "opposite": opp, "angle_excess_deg": float(x), "location": loc})
    report.non_delaunay_edges = rows

    boundary_flagged = int(np.count_nonzero(flagged & ~interior))
    if boundary_flagged:
        report.findings.append(
            Finding.make(
                "paper_boundary_edges",
                INFO,
                f"{boundary_flagged} of the flagged edges are boundary edges (the exact test never rejects one)",
                count=boundary_flagged,
            )
        )
    if hull == "excluded":
        n_untested = int(np.count_nonzero(untested))
        report.findings.append(
            Finding.make(
                "paper_hull_rule",
                INFO,
                f"{n_untested} edges touch a point of the convex hull and were not tested (the abstract's hull rule: "
                f"{int(np.count_nonzero(untested & interior))} interior, {int(np.count_nonzero(untested & ~interior))} "
                "boundary)",
                vertices=np.flatnonzero(ctx.hull_mask),
                count=n_untested,
            )
        )
    missing = sorted(returned - mesh_keys)
    if missing:
        report.findings.append(
            Finding.make(
                "paper_missing_edges",
                INFO,
                f"{len(missing)} edges returned by getStar are not edges of the mesh",
                vertices=np.unique(np.array(missing, dtype=np.int64)),
                count=len(missing),
            )
        )
    report.findings.append(marker)
    report.delaunay = not rows and not report.unused_points and report.boundary_is_convex_hull
    report.seconds = time.perf_counter() - started
    return report


def verify_paper_file(
    path,
    *,
    merge_duplicates: bool = False,
    file_format: str | None = None,
    radius: str = "printed",
    step2: str = "gabriel",
    hull: str = "tested",
) -> Report:
    """Read a mesh file and check it with :func:`verify_paper`.

    The counterpart of :func:`delcheck.check.verify_file` (``--method paper``
    of ``delcheck verify``): 3D height fields are checked in their xy
    projection, and cells other than triangles and lines are reported in an
    ``ignored_cells`` warning. Line cells play no part (the paper's method
    has no constraints).

    Raises
    ------
    delcheck.errors.ReadError
        When the file cannot be read as a mesh.
    """
    from .io import project_to_plane, read_mesh

    data = read_mesh(path, file_format=file_format)
    projection = project_to_plane(data.points)
    report = verify_paper(
        projection.xy,
        data.triangles,
        file=str(path),
        projection=projection.kind,
        merge_duplicates=merge_duplicates,
        radius=radius,
        step2=step2,
        hull=hull,
    )
    if data.ignored_cells:
        kinds = ", ".join(f"{count} {kind}" for kind, count in sorted(data.ignored_cells.items()))
        report.findings.insert(
            0,
            Finding.make(
                "ignored_cells",
                WARNING,
                f"cells other than triangles and lines were ignored: {kinds}",
                count=sum(data.ignored_cells.values()),
            ),
        )
    return report


# ---------------------------------------------------------------------------
# one vertex, shown beside the exact verdicts (delcheck star --method paper)


def _fate(s: PaperStar, w: int) -> str:
    """What became of ``w`` in ``S_p``'s run: the step that removed it, or "returned"."""
    if w in s.star:
        return "returned"
    if w not in s.candidates:
        return "radius"
    if w not in s.after_step2:
        return "step 2"
    if w not in s.after_step3:
        return "step 3"
    return "hull rule"


def inspect_paper_star(
    points: np.ndarray,
    triangles: np.ndarray,
    vertex: int,
    *,
    merge_duplicates: bool = False,
    radius: str = "printed",
    step2: str = "gabriel",
    hull: str = "tested",
):
    """One vertex's run of Algorithms 1 and 2 beside the exact verdicts on its star.

    Parameters
    ----------
    points : array_like of float64, shape (n, 2)
    triangles : array_like of int, shape (m, 3)
    vertex : int
        ``S_p``, a 0-based vertex id.
    merge_duplicates, radius, step2, hull
        As for :func:`verify_paper`.

    Returns
    -------
    info : dict or None
        None when the input is not a valid triangulation. Otherwise the dict of
        :func:`delcheck._star.inspect_star` (link and exact verdict of every
        edge) with the paper's run: ``radius`` (None without one),
        ``candidates`` (``S'``), ``outside_radius`` (how many points of S
        are not in ``S'``), ``removed_by_radius`` (link vertices not in
        ``S'``), ``removed_by_step2``, ``removed_by_step3``,
        ``removed_by_hull_rule`` and ``star`` (``S_t``); and for each edge
        ``paper_here`` and ``paper_there`` (what the runs at this vertex and
        at the other end did with it: ``"returned"``, ``"radius"``,
        ``"step 2"``, ``"step 3"`` or ``"hull rule"``) and ``paper_flagged``
        (neither returned it, as in :func:`verify_paper`; False for an edge
        the hull rule does not test, marked ``paper_untested``).
    findings : list of Finding
        The validity findings.

    Raises
    ------
    delcheck.errors.UsageError
        When ``vertex`` is not a vertex id.
    """
    from ._star import inspect_star
    from .errors import UsageError

    for name, value, allowed in (("radius", radius, RADII), ("step2", step2, STEP2), ("hull", hull, HULL)):
        _choice(name, value, allowed)
    points = np.asarray(points, dtype=np.float64)
    validation = validate(points, triangles, merge_duplicates=merge_duplicates)
    mesh = validation.mesh
    if not validation.valid or mesh is None:
        return None, validation.findings
    if not 0 <= int(vertex) < mesh.n_points:
        raise UsageError(f"vertex {vertex} is not a vertex id in [0, {mesh.n_points})")
    info = inspect_star(mesh, int(vertex)).to_dict()
    n = len(mesh.points)
    active = np.flatnonzero(validation.vertex_map == np.arange(n))
    ctx = _Context(mesh.points, active, radius, step2, hull)
    p = int(vertex)
    own = _star(ctx, p)
    cand = set(own.candidates.tolist())
    info.update(
        method="paper",
        radius_reading=radius,
        step2=step2,
        hull=hull,
        radius=own.radius if math.isfinite(own.radius) else None,
        candidates=own.candidates.tolist(),
        outside_radius=int(len(active) - 1 - len(cand)),
        removed_by_radius=[w for w in info["link"] if w not in cand],
        removed_by_step2=sorted(cand - set(own.after_step2.tolist())),
        removed_by_step3=sorted(set(own.after_step2.tolist()) - set(own.after_step3.tolist())),
        removed_by_hull_rule=sorted(set(own.after_step3.tolist()) - set(own.star.tolist())),
        star=own.star.tolist(),
        hull_point=own.hull_point,
    )
    for e in info["edges"]:
        w = e["edge"][1]
        there = _star(ctx, w)
        e["paper_here"] = _fate(own, w)
        e["paper_there"] = _fate(there, p)
        e["paper_untested"] = bool(ctx.hull_mask[p] or ctx.hull_mask[w])
        e["paper_flagged"] = not e["paper_untested"] and "returned" not in (e["paper_here"], e["paper_there"])
    return info, validation.findings


def inspect_paper_star_file(
    path,
    vertex: int,
    *,
    merge_duplicates: bool = False,
    file_format: str | None = None,
    radius: str = "printed",
    step2: str = "gabriel",
    hull: str = "tested",
):
    """Read a mesh file and run :func:`inspect_paper_star` on it (xy projection).

    Raises
    ------
    delcheck.errors.ReadError
        When the file cannot be read as a mesh.
    delcheck.errors.UsageError
        When ``vertex`` is not a vertex id.
    """
    from .io import project_to_plane, read_mesh

    data = read_mesh(path, file_format=file_format)
    return inspect_paper_star(
        project_to_plane(data.points).xy,
        data.triangles,
        vertex,
        merge_duplicates=merge_duplicates,
        radius=radius,
        step2=step2,
        hull=hull,
    )
