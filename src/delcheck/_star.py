"""Stars, links, and the empty-circle edge test.

The implementation behind :func:`delcheck.star` (public: this module's
:func:`star` and :class:`StarReport`, exported at the top level) and the edge
test :func:`delcheck.check.verify` runs on every interior edge.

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
>>> star_link(square, 0)
StarLink(vertex=0, link=[1, 2, 3], outgoing=[0, 3], closed=False)
>>> star([[0, 0], [1, 0], [1, 1], [0, 1.0]], [[0, 1, 2], [0, 2, 3]], vertex=0).delaunay
True
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from .adapters import as_triangulation
from .engine import fast_kernels, threads
from .errors import InvalidMeshError, UsageError
from .findings import ERROR
from .mesh import Mesh, next_halfedge, prev_halfedge
from .meshdata import points_array, triangles_array
from .predicates import incircle
from .validity import validate

__all__ = [
    "EdgeTest",
    "edge_test",
    "angle_excess_deg",
    "angle_deg",
    "StarLink",
    "star_link",
    "StarEdge",
    "StarReport",
    "star",
    "inspect_star",
]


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


def _quad(mesh: Mesh, e: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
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
            signs = fast.incircle_halfedges_fast(pts, mesh.triangles, mesh.halfedges, parts=threads(mesh.n_triangles))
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


def angle_deg(points: np.ndarray, at: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """The angle (degrees, float) at ``points[at]`` between ``points[a]`` and ``points[b]``, at every scale.

    A float measure, for reports only; a coordinate difference beyond the
    float range is measured on halved points (angles do not change).

    >>> angle_deg(np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]]), np.array([0]), np.array([1]), np.array([2])).tolist()
    [90.0]
    """
    with np.errstate(over="ignore", invalid="ignore"):
        angle = np.degrees(_angle_at(points[at], points[a], points[b]))
    bad = ~np.isfinite(angle)
    if bad.any():
        half = points / 2
        angle[bad] = np.degrees(_angle_at(half[at[bad]], half[a[bad]], half[b[bad]]))
    return angle


def angle_excess_deg(mesh: Mesh, halfedges: np.ndarray) -> np.ndarray:
    """How far the two angles opposite each edge sum past 180 degrees.

    Positive for non-Delaunay edges. Computed in floating point: it measures
    how bad an edge is and serves ``--tolerance``; the verdict itself comes
    from the exact :func:`edge_test`. Finite at every scale: where a
    coordinate difference is beyond the float range (coordinates beyond half
    the largest float) the angles are measured on halved points, which leaves
    them unchanged (exactly, bar subnormals: a float measure anyway).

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
    return angle_excess_rows(pts[a], pts[b], pts[c], pts[d])


def angle_excess_rows(pa: np.ndarray, pb: np.ndarray, pc: np.ndarray, pd: np.ndarray) -> np.ndarray:
    """:func:`angle_excess_deg` of edges ``pa``-``pb`` with opposite vertices ``pc``, ``pd``, given as coordinates.

    Rows whose coordinate differences overflow are measured on halved points.
    """

    def excess(a, b, c, d):
        with np.errstate(over="ignore", invalid="ignore"):
            return np.degrees(_angle_at(c, a, b) + _angle_at(d, a, b)) - 180.0

    x = excess(pa, pb, pc, pd)
    bad = ~np.isfinite(x)
    if bad.any():
        x[bad] = excess(pa[bad] / 2, pb[bad] / 2, pc[bad] / 2, pd[bad] / 2)
    return x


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


def star_link(mesh: Mesh, vertex: int) -> StarLink:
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
    link: list[int] = []
    outgoing: list[int] = []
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


@dataclass(frozen=True)
class StarEdge:
    """The verdict on one edge ``v - w`` of a star.

    Attributes
    ----------
    edge : list of int
        ``[v, w]``: the star's vertex, then the link vertex.
    boundary : bool
        A boundary edge: one triangle, nothing across it to test.
    delaunay : bool
        Exactly locally Delaunay (always True on the boundary).
    cocircular : bool
        The four vertices of its quadrilateral lie on one circle.
    opposite : list of int
        The vertices across it, ascending (one for a boundary edge).
    angle_excess_deg : float or None
        How far the two opposite angles sum past 180 degrees (a float
        measure, :func:`angle_excess_deg`); None on the boundary.
    """

    edge: list[int]
    boundary: bool
    delaunay: bool
    cocircular: bool
    opposite: list[int]
    angle_excess_deg: float | None


@dataclass(frozen=True)
class StarReport:
    """One vertex's star: its link and the exact verdict on every edge from it.

    Attributes
    ----------
    vertex : int
    link : list of int
        The link vertices counter-clockwise around `vertex`; for a boundary
        vertex it starts and ends on the boundary.
    closed : bool
        True for an interior vertex, whose link is a cycle.
    edges : list of StarEdge
        One per link vertex, in the link's order.
    """

    vertex: int
    link: list[int]
    closed: bool
    edges: list[StarEdge]

    @property
    def delaunay(self) -> bool:
        """True when every edge of the star is locally Delaunay."""
        return all(e.delaunay for e in self.edges)

    def to_dict(self) -> dict:
        """The report as plain JSON types, as ``delcheck star --format json`` prints it (without ``file``)."""
        return {
            "vertex": self.vertex,
            "link": list(self.link),
            "closed": self.closed,
            "edges": [dataclasses.asdict(e) for e in self.edges],
        }


def star(points, triangles=None, *, vertex: int, merge_duplicates: bool = False) -> StarReport:
    """The star of ``vertex``: its link and the exact verdict on every edge from it.

    Parameters
    ----------
    points : array_like of float64, shape (n, 2), or a triangulation object
        As for :func:`delcheck.verify`: coordinate arrays with `triangles`,
        or alone any object :func:`delcheck.adapters.as_triangulation` reads.
    triangles : array_like of int, shape (m, 3) or (3m,), optional
        Vertex ids, either orientation; required with coordinate arrays.
    vertex : int
        The vertex id (0-based).
    merge_duplicates : bool
        Weld vertices with identical coordinates first.

    Returns
    -------
    StarReport

    Raises
    ------
    delcheck.errors.UsageError
        Arrays of the wrong shape or type, an object it cannot read, or
        `vertex` not a vertex id.
    delcheck.errors.InvalidMeshError
        When the input is not a valid triangulation (the first error finding).

    Examples
    --------
    >>> kite = [[0, 0], [4, -1], [8, 0], [4, 1.0]]
    >>> report = star(kite, [[0, 1, 2], [0, 2, 3]], vertex=0)
    >>> report.link, [(e.edge, e.delaunay) for e in report.edges]
    ([1, 2, 3], [([0, 1], True), ([0, 2], False), ([0, 3], True)])
    """
    given = as_triangulation(points, triangles)
    validation = validate(
        points_array(given.points), triangles_array(given.triangles), merge_duplicates=merge_duplicates
    )
    mesh = validation.mesh
    if not validation.valid or mesh is None:
        errors = [f"{f.code}: {f.message}" for f in validation.findings if f.severity == ERROR]
        raise InvalidMeshError("not a valid triangulation: " + (errors[0] if errors else "see delcheck.verify"))
    if isinstance(vertex, bool) or not isinstance(vertex, (int, np.integer)) or not 0 <= vertex < mesh.n_points:
        raise UsageError(f"vertex {vertex!r} is not a vertex id in [0, {mesh.n_points})")
    return inspect_star(mesh, int(vertex))


def inspect_star(mesh: Mesh, vertex: int) -> StarReport:
    """The star of ``vertex`` of a validated mesh, with the verdict on every edge from it.

    Parameters
    ----------
    mesh : Mesh
    vertex : int

    Returns
    -------
    StarReport
        The link counter-clockwise, and for each edge ``[v, w]`` to the link
        its :class:`StarEdge`.

    Examples
    --------
    >>> kite = Mesh.from_triangles([[0, 0], [4, -1], [8, 0], [4, 1.0]], [[0, 1, 2], [0, 2, 3]])
    >>> [(e.edge, e.delaunay) for e in inspect_star(kite, 0).edges]
    [([0, 1], True), ([0, 2], False), ([0, 3], True)]
    """
    s = star_link(mesh, vertex)
    flat = mesh.triangles.reshape(-1)
    # Every edge v-w of the star as a half-edge: leaving v, or (for the last
    # link vertex of a boundary vertex) entering v.
    listed = list(s.outgoing)
    if not s.closed and s.link:
        listed.append(int(prev_halfedge(s.outgoing[-1])))
    halfedges = np.array(listed, dtype=np.int64)
    interior = mesh.halfedges[halfedges] >= 0
    inner_halfedges = halfedges[interior]
    tested = edge_test(mesh, inner_halfedges)
    excess = angle_excess_deg(mesh, inner_halfedges)
    opposite = tested.opposites()
    edges, k = [], 0
    for h, w, inner in zip(halfedges.tolist(), s.link, interior.tolist()):
        if inner:
            sign = int(tested.sign[k])
            edges.append(
                StarEdge([int(vertex), int(w)], False, sign <= 0, sign == 0, opposite[k].tolist(), float(excess[k]))
            )
            k += 1
        else:
            # A boundary edge has one triangle: nothing lies across it to test.
            edges.append(StarEdge([int(vertex), int(w)], True, True, False, [int(flat[prev_halfedge(h)])], None))
    return StarReport(int(vertex), s.link, s.closed, edges)
