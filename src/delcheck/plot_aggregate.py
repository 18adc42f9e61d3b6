"""What pictures of big meshes need, in numpy: density per cell, the worst clusters, one edge's detail.

A million-triangle mesh has more edges than a picture has pixels, so
:mod:`delcheck.plot` and :mod:`delcheck.html_report` draw such views as
counts per cell of a regular grid (:func:`cell_counts`), with the densest
places of non-Delaunay edges named (:func:`worst_clusters`). Close in they
draw the edges themselves; :func:`edge_detail` says everything about one
edge: its two triangles, the circumcircle the opposite vertex violates (for
drawing) and the exact verdict.

Everything here only places things in a picture: the verdicts come from the
exact predicates (:func:`delcheck._star.inspect_star`).

>>> import numpy as np
>>> grid = cell_counts(np.array([[0.1, 0.1], [0.9, 0.9], [0.8, 0.9], [2.0, 0.0]]), (0, 0, 1, 1), (2, 2))
>>> grid.tolist()  # row 0 is the bottom row; the point outside is not counted
[[1, 0], [0, 2]]
"""

from __future__ import annotations

from dataclasses import dataclass
from itertools import chain
from operator import itemgetter
from typing import TYPE_CHECKING

import numpy as np

from .errors import UsageError
from .mesh import unique_edges

if TYPE_CHECKING:  # pragma: no cover
    from .report import Report

__all__ = [
    "PictureCheck",
    "picture_check",
    "Bounds",
    "cell_counts",
    "grid_shape",
    "in_view",
    "Cluster",
    "worst_clusters",
    "EdgeDetail",
    "edge_detail",
    "circumcircle",
    "AGGREGATE_ABOVE",
]

#: Bounds are ``(x0, y0, x1, y1)`` with ``x0 < x1`` and ``y0 < y1``.
Bounds = tuple

#: Above this many edges per output pixel of the view, single edges cannot be
#: told apart (an edge of a uniform mesh is then shorter than about 5 pixels)
#: and a view is drawn aggregated.
AGGREGATE_ABOVE = 0.1


def grid_shape(bounds: Bounds, long_side: int) -> tuple[int, int]:
    """``(rows, columns)`` of a grid of square cells over ``bounds``, ``long_side`` cells along the longer side.

    >>> grid_shape((0, 0, 2, 1), 100)
    (50, 100)
    """
    x0, y0, x1, y1 = bounds
    w, h = float(x1 - x0), float(y1 - y0)
    if not (w > 0 and h > 0):
        return (long_side, long_side)
    if w >= h:
        return (max(1, int(round(long_side * h / w))), long_side)
    return (long_side, max(1, int(round(long_side * w / h))))


def cell_counts(xy: np.ndarray, bounds: Bounds, shape: tuple[int, int]) -> np.ndarray:
    """How many of the points ``xy`` fall in each cell of a grid over ``bounds``.

    Parameters
    ----------
    xy : ndarray of float64, shape (k, 2)
    bounds : (x0, y0, x1, y1)
    shape : (rows, columns)

    Returns
    -------
    ndarray of int64, shape ``shape``
        Row 0 is the bottom (``y0``). Points outside the bounds (or not
        finite) are not counted; a point on the top or right edge counts in
        the last cell.
    """
    rows, cols = shape
    x0, y0, x1, y1 = (float(v) for v in bounds)
    xy = np.asarray(xy, dtype=np.float64).reshape(-1, 2)
    with np.errstate(invalid="ignore", over="ignore"):
        fx = (xy[:, 0] - x0) * (cols / (x1 - x0))
        fy = (xy[:, 1] - y0) * (rows / (y1 - y0))
        inside = (fx >= 0) & (fx <= cols) & (fy >= 0) & (fy <= rows)
    cx = np.minimum(fx[inside].astype(np.int64), cols - 1)
    cy = np.minimum(fy[inside].astype(np.int64), rows - 1)
    return np.bincount(cy * cols + cx, minlength=rows * cols).reshape(rows, cols)


def in_view(points: np.ndarray, rows: np.ndarray, bounds: Bounds) -> np.ndarray:
    """Which rows of vertex ids (triangles or edges) a view of ``bounds`` may show: a boolean mask.

    A row is kept when the bounding box of its vertices meets the view, so
    long triangles or edges crossing the view are kept too.

    >>> pts = np.array([[0.0, 0.0], [1.0, 0.0], [5.0, 5.0], [-1.0, 0.5]])
    >>> in_view(pts, np.array([[0, 1], [2, 2], [3, 1]]), (0.2, 0.2, 0.8, 0.8)).tolist()
    [False, False, True]
    """
    x0, y0, x1, y1 = bounds
    p = points[rows]
    lo, hi = p.min(axis=1), p.max(axis=1)
    return (hi[:, 0] >= x0) & (lo[:, 0] <= x1) & (hi[:, 1] >= y0) & (lo[:, 1] <= y1)


@dataclass(frozen=True)
class Cluster:
    """A place with many non-Delaunay edges.

    Attributes
    ----------
    count : int
        Edges counted in the block of cells.
    x, y : float
        The count-weighted centre of the block's cells.
    bounds : (x0, y0, x1, y1)
        The block.
    """

    count: int
    x: float
    y: float
    bounds: tuple


def worst_clusters(counts: np.ndarray, bounds: Bounds, k: int = 5, block: int = 0) -> list[Cluster]:
    """The ``k`` blocks of cells with the most counts, apart from each other.

    Parameters
    ----------
    counts : ndarray, shape (rows, columns)
        From :func:`cell_counts` over ``bounds``.
    bounds : (x0, y0, x1, y1)
    k : int
    block : int
        Cells per side of a block; by default a sixteenth of the longer side.

    Returns
    -------
    list of Cluster
        Worst first; blocks with no count are never returned, and no two
        returned blocks touch (a block's neighbours are dropped once it is
        taken, so one dense place is one cluster).

    >>> grid = np.zeros((8, 8), dtype=np.int64); grid[7, 0] = 5; grid[0, 7] = 2; grid[0, 6] = 1
    >>> [(c.count, round(c.x, 4), c.y) for c in worst_clusters(grid, (0, 0, 8, 8), block=2)]
    [(5, 0.5, 7.5), (3, 7.1667, 0.5)]
    """
    rows, cols = counts.shape
    block = block or max(1, max(rows, cols) // 16)
    br, bc = -(-rows // block), -(-cols // block)
    padded = np.zeros((br * block, bc * block), dtype=np.float64)
    padded[:rows, :cols] = counts
    sums = padded.reshape(br, block, bc, block).sum(axis=(1, 3))
    x0, y0, x1, y1 = (float(v) for v in bounds)
    cw, ch = (x1 - x0) / cols, (y1 - y0) / rows
    taken: list[Cluster] = []
    order = np.argsort(-sums, axis=None, kind="stable")
    blocked = np.zeros_like(sums, dtype=bool)
    for flat in order:
        if len(taken) == k:
            break
        r, c = divmod(int(flat), bc)
        if sums[r, c] <= 0:
            break
        if blocked[r, c]:
            continue
        blocked[max(r - 1, 0) : r + 2, max(c - 1, 0) : c + 2] = True
        cells = padded[r * block : (r + 1) * block, c * block : (c + 1) * block]
        yy, xx = np.nonzero(cells)
        w = cells[yy, xx]
        cx = x0 + (c * block + (xx + 0.5)) * cw
        cy = y0 + (r * block + (yy + 0.5)) * ch
        taken.append(
            Cluster(
                int(round(w.sum())),
                float((cx * w).sum() / w.sum()),
                float((cy * w).sum() / w.sum()),
                (
                    x0 + c * block * cw,
                    y0 + r * block * ch,
                    x0 + min((c + 1) * block, cols) * cw,
                    y0 + min((r + 1) * block, rows) * ch,
                ),
            )
        )
    return taken


def circumcircle(a, b, c) -> tuple[float, float, float]:
    """Centre and radius of the circle through three points, in floating point (for drawing only).

    >>> circumcircle((0.0, 0.0), (2.0, 0.0), (0.0, 2.0))
    (1.0, 1.0, 1.4142135623730951)
    """
    ax, ay = float(a[0]), float(a[1])
    bx, by = float(b[0]) - ax, float(b[1]) - ay
    cx, cy = float(c[0]) - ax, float(c[1]) - ay
    d = 2.0 * (bx * cy - by * cx)
    if d == 0.0:
        return float("nan"), float("nan"), float("inf")
    b2, c2 = bx * bx + by * by, cx * cx + cy * cy
    ux = (cy * b2 - by * c2) / d
    uy = (bx * c2 - cx * b2) / d
    return ax + ux, ay + uy, float(np.hypot(ux, uy))


@dataclass(frozen=True)
class EdgeDetail:
    """One edge ``(i, j)`` and what makes it (non-)Delaunay.

    Attributes
    ----------
    edge : (int, int)
        ``i < j``.
    triangles : list of int
        The ids (rows of the input's triangles) of the one or two triangles
        that have the edge.
    opposite : list of int
        The vertex opposite the edge in each of those triangles, in the same order.
    delaunay : bool
        The exact verdict (a boundary edge is Delaunay: nothing lies across it).
    boundary : bool
    angle_excess_deg : float or None
        How far the two opposite angles sum past 180 degrees; None on the boundary.
    circle : (x, y, r) or None
        The circle through ``i``, ``j`` and the first opposite vertex; the
        other one lies strictly inside it when the edge is not Delaunay.
    """

    edge: tuple
    triangles: list
    opposite: list
    delaunay: bool
    boundary: bool
    angle_excess_deg: float | None
    circle: tuple | None


def edge_detail(mesh, triangles: np.ndarray, i: int, j: int) -> EdgeDetail:
    """Everything about the edge ``(i, j)`` of a valid mesh.

    Parameters
    ----------
    mesh : delcheck.mesh.Mesh
        The validated, counter-clockwise mesh (same triangle order as ``triangles``).
    triangles : ndarray of int64, shape (m, 3)
        The input's triangles, for the ids reported.
    i, j : int
        Vertex ids.

    Returns
    -------
    EdgeDetail

    Raises
    ------
    delcheck.errors.UsageError
        ``(i, j)`` is not an edge of the mesh.
    """
    from ._star import inspect_star

    i, j = int(i), int(j)
    n = mesh.n_points
    for v in (i, j):
        if not 0 <= v < n:
            raise UsageError(f"edge vertex {v} is not a vertex id in [0, {n})")
    has = (mesh.triangles == i).any(axis=1) & (mesh.triangles == j).any(axis=1)
    tris = np.flatnonzero(has)
    if i == j or len(tris) == 0:
        raise UsageError(f"({i}, {j}) is not an edge of the mesh")
    info = inspect_star(mesh, i)
    entry = next((e for e in info.edges if e.edge[1] == j), None)
    if entry is None:  # a non-manifold fan: the validated mesh has no such star edge
        raise UsageError(f"({i}, {j}) is not an edge of the mesh's star of {i}")
    opposite = [int(next(v for v in mesh.triangles[t] if v not in (i, j))) for t in tris]
    circle = circumcircle(mesh.points[i], mesh.points[j], mesh.points[opposite[0]])
    return EdgeDetail(
        (min(i, j), max(i, j)),
        tris.tolist(),
        opposite,
        entry.delaunay,
        entry.boundary,
        entry.angle_excess_deg,
        circle,
    )


@dataclass
class PictureCheck:
    """:func:`delcheck.check.verify`'s verdict with its non-Delaunay edges as one array.

    A picture needs the edges' endpoints only; the report's rows (a dict per
    edge, with its angle excess and midpoint) take most of the check's time
    on a mesh with 300k of them.

    Attributes
    ----------
    report : delcheck.report.Report
        The report :func:`~delcheck.check.verify` gives (findings, unused
        points, hull, verdict), except that ``non_delaunay_edges`` is empty.
    non_delaunay_edges : ndarray of int64, shape (k, 2)
        ``(i, j)``, ``i < j``, sorted: the edges of verify's rows.
    """

    report: Report
    non_delaunay_edges: np.ndarray

    @property
    def valid(self) -> bool:
        return self.report.valid

    @property
    def delaunay(self) -> bool:
        return self.report.delaunay


def picture_check(
    points: np.ndarray,
    triangles: np.ndarray,
    *,
    merge_duplicates: bool = False,
    file: str | None = None,
    projection: str = "2d",
) -> PictureCheck:
    """Check a mesh as :func:`delcheck.check.verify` does (Delaunay mode, exact), for a picture.

    The same steps: :func:`~delcheck.validity.validate`,
    :func:`~delcheck.check.record_coverage` and the exact
    :func:`~delcheck._star.edge_test`; only the per-edge rows are not built.

    Returns
    -------
    PictureCheck
    """
    from ._star import edge_test
    from .check import record_coverage
    from .findings import ERROR, INFO, Finding
    from .report import Report
    from .validity import validate

    points = np.asarray(points, dtype=np.float64)
    triangles = np.asarray(triangles).reshape(-1, 3)
    report = Report(file=file, points=len(points), triangles=len(triangles), projection=projection)
    if projection == "height_field":
        report.findings.append(
            Finding.make("height_field", INFO, "3D height field (terrain): checked in its xy projection")
        )
    none = np.zeros((0, 2), dtype=np.int64)
    validation = validate(points, triangles, merge_duplicates=merge_duplicates, copy=False)
    report.findings.extend(validation.findings)
    if validation.mesh is None or any(f.severity == ERROR for f in report.findings):
        return PictureCheck(report, none)
    record_coverage(report, validation)
    test = edge_test(validation.mesh, signs=validation.halfedge_signs)
    report.interior_edges = len(test.halfedge)
    report.cocircular_edges = int(np.count_nonzero(test.sign == 0))
    bad = test.endpoints(np.flatnonzero(test.sign > 0))
    bad = bad[np.lexsort((bad[:, 1], bad[:, 0]))]
    report.delaunay = not len(bad) and not report.unused_points and report.boundary_is_convex_hull
    return PictureCheck(report, bad)


def new_edges(old_tris: np.ndarray, new_tris: np.ndarray, n: int) -> np.ndarray:
    """Edges of ``new_tris`` that are not edges of ``old_tris``, as ``(i, j)``, ``i < j``."""
    new = unique_edges(new_tris)
    old = unique_edges(old_tris)
    keep = ~np.isin(new[:, 0] * np.int64(n) + new[:, 1], old[:, 0] * np.int64(n) + old[:, 1])
    return new[keep]


def report_column(rows: list, key: str, width: int = 2) -> np.ndarray:
    """One list-valued field of report rows (``"edge"``, ``"opposite"``) as an int64 array, shape (len(rows), width).

    >>> report_column([{"edge": [0, 2]}, {"edge": [1, 3]}], "edge").tolist()
    [[0, 2], [1, 3]]
    """
    flat = np.fromiter(chain.from_iterable(map(itemgetter(key), rows)), dtype=np.int64, count=width * len(rows))
    return flat.reshape(-1, width)
