"""Stars, links, and the empty-circle edge test.

The star of a vertex ``v`` is the set of triangles around it; its link is the
ring of their far vertices. In the half-edge layout the star of ``v`` is the
set of half-edges leaving ``v``, so testing every star at once is testing
every half-edge at once: :func:`edge_test` does that in one vectorised pass.

An interior edge ``a -> b`` with ``c`` opposite in its own triangle and ``d``
opposite in its twin's is locally Delaunay iff ``incircle(a, b, c, d) <= 0``:
``d`` is not strictly inside the circle through the counter-clockwise
``a, b, c``. Equality (cocircular) counts as Delaunay.

>>> import numpy as np
>>> from delcheck.mesh import Mesh
>>> square = Mesh.from_triangles([[0, 0], [1, 0], [1, 1], [0, 1.0]], [[0, 1, 2], [0, 2, 3]])
>>> test = edge_test(square)
>>> test.edges.tolist(), test.opposite.tolist(), test.sign.tolist()
([[0, 2]], [[1, 3]], [0])
>>> star(square, 0)
StarLink(vertex=0, link=[1, 2, 3], outgoing=[0, 3], closed=False)
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .engine import fast_kernels
from .mesh import Mesh, next_halfedge, prev_halfedge
from .predicates import incircle

__all__ = ["EdgeTest", "edge_test", "angle_excess_deg", "StarLink", "star", "inspect_star"]


@dataclass(frozen=True)
class EdgeTest:
    """The empty-circle test of interior edges, one row per undirected edge.

    Attributes
    ----------
    mesh : Mesh
    halfedge : ndarray of int64, shape (k,)
        The half-edge ``e`` of each edge with ``e < halfedges[e]``.
    sign : ndarray of int8, shape (k,)
        ``incircle`` of the edge's quadrilateral: ``> 0`` not Delaunay,
        ``0`` cocircular, ``< 0`` Delaunay.
    """

    mesh: Mesh
    halfedge: np.ndarray
    sign: np.ndarray

    def endpoints(self, rows: np.ndarray | None = None) -> np.ndarray:
        """Endpoints ``(i, j)``, ``i < j``, of the edges in ``rows`` (all by default); shape (r, 2)."""
        e = self.halfedge if rows is None else self.halfedge[rows]
        a, b = self.mesh.triangles.reshape(-1)[e], self.mesh.triangles.reshape(-1)[next_halfedge(e)]
        return np.stack([np.minimum(a, b), np.maximum(a, b)], axis=1)

    def opposites(self, rows: np.ndarray | None = None) -> np.ndarray:
        """The two vertices opposite each edge in ``rows``, ascending; shape (r, 2)."""
        e = self.halfedge if rows is None else self.halfedge[rows]
        _, _, c, d = _quad(self.mesh, e)
        return np.stack([np.minimum(c, d), np.maximum(c, d)], axis=1)

    @property
    def edges(self) -> np.ndarray:
        return self.endpoints()

    @property
    def opposite(self) -> np.ndarray:
        return self.opposites()


def _quad(mesh: Mesh, e: np.ndarray):
    flat = mesh.triangles.reshape(-1)
    a, b = flat[e], flat[next_halfedge(e)]
    c = flat[prev_halfedge(e)]
    d = flat[prev_halfedge(mesh.halfedges[e])]
    return a, b, c, d


def edge_test(mesh: Mesh, halfedges: np.ndarray | None = None, *, signs: np.ndarray | None = None) -> EdgeTest:
    """Test interior edges against the empty-circle property, exactly.

    Parameters
    ----------
    mesh : Mesh
    halfedges : ndarray of int64, optional
        Half-edges to test; by default every interior edge once.
    signs : ndarray of int8, shape (3m,), optional
        Signs per half-edge already computed by the compiled pass
        (:attr:`delcheck.validity.Validation.halfedge_signs`).

    Returns
    -------
    EdgeTest
    """
    pts = mesh.points
    fast = fast_kernels(mesh.n_triangles) if halfedges is None else None
    if fast is not None:
        if signs is None:
            signs = fast.incircle_halfedges_fast(pts, mesh.triangles, mesh.halfedges)
        halfedges = np.flatnonzero(mesh.halfedges > np.arange(len(mesh.halfedges)))
        sign = signs[halfedges]
        undecided = np.flatnonzero(sign == fast.UNDECIDED)
        if len(undecided):
            a, b, c, d = _quad(mesh, halfedges[undecided])
            sign[undecided] = incircle(pts[a], pts[b], pts[c], pts[d])
    else:
        if halfedges is None:
            halfedges = np.flatnonzero(mesh.halfedges > np.arange(len(mesh.halfedges)))
        a, b, c, d = _quad(mesh, halfedges)
        sign = incircle(pts[a], pts[b], pts[c], pts[d])
    return EdgeTest(mesh=mesh, halfedge=halfedges, sign=sign)


def _angle_at(p: np.ndarray, q: np.ndarray, r: np.ndarray) -> np.ndarray:
    u, v = q - p, r - p
    # Scale each vector to unit max-norm so products neither overflow nor underflow.
    u = u / np.abs(u).max(axis=1, keepdims=True)
    v = v / np.abs(v).max(axis=1, keepdims=True)
    cross = u[:, 0] * v[:, 1] - u[:, 1] * v[:, 0]
    dot = u[:, 0] * v[:, 0] + u[:, 1] * v[:, 1]
    return np.arctan2(np.abs(cross), dot)


def angle_excess_deg(mesh: Mesh, halfedges: np.ndarray) -> np.ndarray:
    """How far the two angles opposite each edge sum past 180 degrees.

    Positive for non-Delaunay edges. Computed in floating point: it measures
    how bad an edge is and serves ``--tolerance``; the verdict itself comes
    from the exact :func:`edge_test`. A coordinate difference beyond the
    float range (coordinates beyond half the largest float) makes it NaN, with
    numpy's overflow warning; :func:`inspect_star` and
    :func:`delcheck.check.verify` measure those angles on halved points.

    Parameters
    ----------
    mesh : Mesh
    halfedges : ndarray of int64, shape (k,)

    Returns
    -------
    ndarray of float64, shape (k,)
    """
    a, b, c, d = _quad(mesh, np.asarray(halfedges, dtype=np.int64))
    pts = mesh.points
    total = _angle_at(pts[c], pts[a], pts[b]) + _angle_at(pts[d], pts[a], pts[b])
    return np.degrees(total) - 180.0


@dataclass(frozen=True)
class StarLink:
    """The star of one vertex.

    Attributes
    ----------
    vertex : int
    link : list of int
        The link vertices in counter-clockwise order around ``vertex``. For a
        boundary vertex it starts and ends on the boundary.
    outgoing : list of int
        The half-edge from ``vertex`` to each link vertex that has one, in
        the same order (a boundary vertex's last link vertex is reached by an
        incoming half-edge only).
    closed : bool
        True for an interior vertex, whose link is a cycle.
    """

    vertex: int
    link: list[int]
    outgoing: list[int]
    closed: bool


def star(mesh: Mesh, vertex: int) -> StarLink:
    """The star and ordered link of ``vertex``.

    Rotating counter-clockwise around ``v``, the half-edge after ``v -> w``
    is the twin of the half-edge entering ``v`` in the same triangle.

    Parameters
    ----------
    mesh : Mesh
    vertex : int

    Returns
    -------
    StarLink
        Empty link when no triangle uses ``vertex``.
    """
    flat = mesh.triangles.reshape(-1)
    leaving = np.flatnonzero(flat == vertex)
    if len(leaving) == 0:
        return StarLink(int(vertex), [], [], False)
    # A boundary vertex's rotation starts at its outgoing boundary half-edge.
    first = leaving[mesh.halfedges[leaving] < 0]
    start = int(first[0]) if len(first) else int(leaving[0])
    link, outgoing = [], []
    e = start
    while True:
        outgoing.append(e)
        link.append(int(flat[next_halfedge(e)]))
        incoming = int(prev_halfedge(e))
        twin = int(mesh.halfedges[incoming])
        if twin < 0:
            link.append(int(flat[incoming]))
            return StarLink(int(vertex), link, outgoing, False)
        e = twin
        if e == start or len(outgoing) > len(leaving):
            return StarLink(int(vertex), link, outgoing, True)


def inspect_star(mesh: Mesh, vertex: int) -> dict:
    """The star of ``vertex`` with the verdict on every edge from it.

    Parameters
    ----------
    mesh : Mesh
    vertex : int

    Returns
    -------
    dict
        ``{"vertex": v, "link": [...], "closed": bool, "edges": [...]}``, the
        link counter-clockwise, and for each edge ``[v, w]`` to the link:
        ``delaunay`` (exact), ``boundary``, ``cocircular``, ``opposite`` (the
        vertices across it, ascending) and ``angle_excess_deg``.

    Examples
    --------
    >>> kite = Mesh.from_triangles([[0, 0], [4, -1], [8, 0], [4, 1.0]], [[0, 1, 2], [0, 2, 3]])
    >>> [(e["edge"], e["delaunay"]) for e in inspect_star(kite, 0)["edges"]]
    [([0, 1], True), ([0, 2], False), ([0, 3], True)]
    """
    s = star(mesh, vertex)
    flat = mesh.triangles.reshape(-1)
    # Every edge v-w of the star as a half-edge: leaving v, or (for the last
    # link vertex of a boundary vertex) entering v.
    halfedges = list(s.outgoing)
    if not s.closed and s.link:
        halfedges.append(int(prev_halfedge(s.outgoing[-1])))
    halfedges = np.array(halfedges, dtype=np.int64)
    interior = mesh.halfedges[halfedges] >= 0
    from .check import _angle_excess  # finite at every scale; check imports this module

    tested = edge_test(mesh, halfedges[interior]) if interior.any() else None
    excess = _angle_excess(mesh, halfedges[interior]) if interior.any() else np.zeros(0)
    edges, k = [], 0
    for h, w, inner in zip(halfedges.tolist(), s.link, interior.tolist()):
        entry = {"edge": [int(vertex), int(w)], "boundary": not inner}
        if inner:
            sign = int(tested.sign[k])
            entry.update(
                delaunay=sign <= 0,
                cocircular=sign == 0,
                opposite=tested.opposite[k].tolist(),
                angle_excess_deg=float(excess[k]),
            )
            k += 1
        else:
            # A boundary edge has one triangle: nothing lies across it to test.
            entry.update(delaunay=True, cocircular=False, opposite=[int(flat[prev_halfedge(h)])], angle_excess_deg=None)
        edges.append(entry)
    return {"vertex": int(vertex), "link": s.link, "closed": s.closed, "edges": edges}
