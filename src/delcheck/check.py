"""``verify``: is this triangulation Delaunay? The library entry point behind ``delcheck verify``.

>>> import numpy as np
>>> square = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])
>>> r = verify(square, np.array([[0, 1, 2], [0, 2, 3]]))
>>> r.delaunay, r.cocircular_edges, r.exit_code
(True, 1, 0)
>>> kite = np.array([[0.0, 0.0], [4.0, -1.0], [8.0, 0.0], [4.0, 1.0]])
>>> r = verify(kite, np.array([[0, 1, 2], [0, 2, 3]]))
>>> r.delaunay, r.non_delaunay_edges[0]["edge"], r.non_delaunay_edges[0]["opposite"]
(False, [0, 2], [1, 3])
"""

from __future__ import annotations

import time

import numpy as np

from ._star import angle_deg, angle_excess_deg, edge_test
from .adapters import as_triangulation
from .errors import UsageError
from .findings import ERROR, INFO, WARNING, Finding
from .mesh import edge_endpoints, next_halfedge, prev_halfedge
from .meshdata import points_array, triangles_array
from .predicates import indiametral
from .report import Report
from .validity import validate

__all__ = ["verify", "Report", "MODES"]

MODES = ("delaunay", "constrained", "conforming")


def _constraint_keys(lines: np.ndarray, vertex_map: np.ndarray, n: int) -> np.ndarray:
    a, b = vertex_map[lines[:, 0]], vertex_map[lines[:, 1]]
    return np.unique(np.minimum(a, b) * n + np.maximum(a, b))


def invalid_lines(segments: np.ndarray, n: int) -> np.ndarray:
    """Rows of the constraint ``segments`` (k, 2) with a vertex id outside ``[0, n)`` or a repeated one."""
    return np.flatnonzero(((segments < 0) | (segments >= n)).any(axis=1) | (segments[:, 0] == segments[:, 1]))


def invalid_constraints_finding(count: int, n: int) -> Finding:
    """The error that ``count`` line cells are not segments between two vertices of the ``n``."""
    return Finding.make(
        "invalid_constraints", ERROR, f"{count} line cells use vertex ids outside [0, {n}) or repeat one", count=count
    )


def record_missing_constraints(report: Report, missing: np.ndarray, n: int) -> None:
    """Record the constraint edges of keys ``missing`` (``lo * n + hi``, sorted) that are no edge of the mesh."""
    report.missing_constraints = np.stack([missing // n, missing % n], axis=1).tolist()
    report.findings.append(
        Finding.make(
            "constraint_not_in_mesh",
            WARNING,
            f"{len(missing)} constraint segments are not edges of the triangulation",
            vertices=np.unique(report.missing_constraints),
            count=len(missing),
        )
    )


def _lines_array(lines) -> np.ndarray:
    """Constraint segments (None: none) as int64 of shape (k, 2), flat (2k,) reshaped; UsageError otherwise."""
    segments = np.asarray([] if lines is None else lines)
    if segments.size == 0:
        return np.zeros((0, 2), dtype=np.int64)
    if (
        segments.dtype.kind not in "iu"
        or segments.size % 2
        or segments.ndim > 2
        or (segments.ndim == 2 and segments.shape[1] != 2)
    ):
        raise UsageError(
            f"lines must be integer vertex ids of shape (k, 2), not {segments.dtype} of shape {segments.shape}"
        )
    return segments.astype(np.int64, copy=False).reshape(-1, 2)


def edge_midpoints(points: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Midpoints of the segments ``points[a]``-``points[b]``, finite for every finite input.

    ``(p + q) / 2`` overflows when both coordinates are beyond half the largest
    float; there ``p / 2 + q / 2`` is used instead (the halvings are exact there).

    >>> big = np.array([[1.5e308, 0.0], [1.7e308, 2.0]])
    >>> edge_midpoints(big, np.array([0]), np.array([1])).tolist()
    [[1.6e+308, 1.0]]
    """
    p, q = points[a], points[b]
    with np.errstate(over="ignore"):
        mid = (p + q) / 2
    bad = ~np.isfinite(mid)
    if bad.any():
        mid[bad] = p[bad] / 2 + q[bad] / 2
    return mid


def non_gabriel_boundary_edges(mesh, tolerance_deg: float | None = None) -> tuple[list[dict], int, int]:
    """Boundary edges whose opposite vertex is strictly inside their diametral circle, exactly.

    A boundary edge ``ab`` of triangle ``abc`` is Gabriel when ``c`` is not
    strictly inside the circle with diameter ``ab`` (the angle at ``c`` is at
    most 90 degrees; :func:`delcheck.predicates.indiametral`); then the
    triangle's circumcentre is on the domain's side of the edge.

    Parameters
    ----------
    mesh : Mesh
    tolerance_deg : float, optional
        Accept an edge whose angle at ``c`` is at most ``90 + tolerance_deg``.

    Returns
    -------
    rows : list of dict
        ``{"edge": [i, j], "opposite": k, "angle_deg": x}``, ``i < j``, sorted
        by edge; ``angle_deg`` is the angle at ``k`` (float, > 90).
    boundary_edges : int
        Boundary edges tested.
    tolerated : int
        Edges accepted by ``tolerance_deg``.
    """
    flat = mesh.triangles.reshape(-1)
    e = mesh.boundary_halfedges()
    a, b, c = flat[e], flat[next_halfedge(e)], flat[prev_halfedge(e)]
    pts = mesh.points
    failing = np.flatnonzero(indiametral(pts[a], pts[b], pts[c]) > 0)
    a, b, c = a[failing], b[failing], c[failing]
    rows, tolerated = non_gabriel_rows(a, b, c, angle_deg(pts, c, a, b), tolerance_deg)
    return rows, len(e), tolerated


def non_gabriel_rows(a, b, c, angle: np.ndarray, tolerance_deg: float | None) -> tuple[list[dict], int]:
    """The report's rows of the non-Gabriel boundary edges ``a``-``b`` (``c`` opposite, ``angle`` at it), sorted,
    and how many ``tolerance_deg`` accepted."""
    tolerated = 0
    if tolerance_deg is not None:
        kept = angle - 90.0 > tolerance_deg
        tolerated = int(np.count_nonzero(~kept))
        a, b, c, angle = a[kept], b[kept], c[kept], angle[kept]
    lo, hi = np.minimum(a, b), np.maximum(a, b)
    order = np.lexsort((hi, lo))
    rows = [
        {"edge": [i, j], "opposite": k, "angle_deg": x}
        for i, j, k, x in zip(lo[order].tolist(), hi[order].tolist(), c[order].tolist(), angle[order].tolist())
    ]
    return rows, tolerated


def record_non_gabriel(report: Report, rows: list[dict], boundary_edges: int, tolerated: int) -> str:
    """Record the conforming check of the boundary; the kinds of edges ``conclude`` says were tolerated."""
    report.non_gabriel_boundary_edges, report.boundary_edges = rows, boundary_edges
    if not tolerated:
        return "non-Delaunay edges"
    kinds = (
        f"non-Delaunay edges and {tolerated} non-Gabriel boundary edges"
        if report.tolerated_edges
        else "non-Gabriel boundary edges"
    )
    report.tolerated_edges += tolerated
    return kinds


def record_coverage(report: Report, validation) -> None:
    """Mark ``report`` valid and record what the valid mesh covers: unused points and the hull."""
    report.valid = True
    report.unused_points = validation.unused_points.tolist()
    report.duplicate_points = validation.duplicates.tolist()
    report.boundary_is_convex_hull = validation.boundary_is_convex_hull
    if len(validation.unused_points):
        report.findings.append(
            Finding.make(
                "unused_points",
                WARNING,
                f"{len(validation.unused_points)} points are used by no triangle: the triangulation does not cover S",
                vertices=validation.unused_points,
            )
        )
    if not validation.boundary_is_convex_hull:
        report.findings.append(
            Finding.make(
                "boundary_not_convex_hull",
                WARNING if report.mode == "delaunay" else INFO,
                "the boundary is not the convex hull of the points (holes or concavities)",
            )
        )


def verify(
    points,
    triangles: np.ndarray | None = None,
    lines: np.ndarray | None = None,
    *,
    mode: str = "delaunay",
    merge_duplicates: bool = False,
    tolerance_deg: float | None = None,
    projection: str = "2d",
    file: str | None = None,
    conforming: bool = False,
) -> Report:
    """Check exactly whether ``triangles`` is a Delaunay triangulation.

    Parameters
    ----------
    points : array_like of float64, shape (n, 2), or a triangulation object
        The point set S (every vertex, used or not); or Delaunator's flat
        ``[x0, y0, x1, y1, ...]``. Alone, without `triangles`: a
        ``scipy.spatial.Delaunay``, a Triangle dict, a ``meshio.Mesh``, a
        ``trimesh.Trimesh``, a pyvista mesh or a tuple ``(points, triangles[,
        lines])``, read by :func:`delcheck.adapters.as_triangulation` (3-D
        points are checked in their xy projection, as for files).
    triangles : array_like of int, shape (m, 3) or (3m,), optional
        Vertex ids, either orientation; required with coordinate arrays.
    lines : array_like of int, shape (k, 2), optional
        Constraint segments, fixed in ``mode="constrained"``; ignored otherwise.
    mode : {"delaunay", "constrained", "conforming"}
        ``"delaunay"``: is this the Delaunay triangulation of S? Every point
        must be used, the boundary must be the convex hull, and every interior
        edge must be locally Delaunay. ``"constrained"``: is this a constrained
        Delaunay triangulation of its own domain? Boundary edges and ``lines``
        are fixed; every other edge must be locally Delaunay.
        ``"conforming"``: the constrained check made strict, for finite-volume
        meshes: every interior edge, ``lines`` included, must be locally
        Delaunay, and every boundary edge Gabriel (the vertex opposite it
        not strictly inside its diametral circle); as in ``"constrained"``
        the domain is the mesh's own, every point must be used and every
        line an edge.
    merge_duplicates : bool
        Weld vertices with identical coordinates first (reported as a warning).
    tolerance_deg : float, optional
        Accept a non-Delaunay edge whose opposite angles sum to at most
        ``180 + tolerance_deg`` degrees. By default the check is exact.
    projection : str
        How ``points`` were obtained (``"2d"``, ``"planar"``, ``"height_field"``),
        recorded in the report.
    file : str, optional
        The input path, recorded in the report.
    conforming : bool, default False
        The same as ``mode="conforming"`` (which it overrides).

    Returns
    -------
    Report

    Raises
    ------
    delcheck.errors.UsageError
        For an object it cannot read a triangulation from, arrays of the wrong
        shape or type, or a bad `mode` or `tolerance_deg`.

    Examples
    --------
    >>> from scipy.spatial import Delaunay
    >>> square = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])
    >>> verify(Delaunay(square)).delaunay
    True
    >>> verify(square.reshape(-1), [0, 1, 2, 0, 2, 3]).cocircular_edges  # Delaunator's flat arrays
    1
    """
    if conforming:
        mode = "conforming"
    given = as_triangulation(points, triangles, lines)
    points, triangles, lines = given.points, given.triangles, given.lines
    projection = given.projection or projection
    if mode not in MODES:
        raise UsageError(f"mode must be one of {MODES}, not {mode!r}")
    if tolerance_deg is not None and not (np.isfinite(tolerance_deg) and tolerance_deg >= 0):
        raise UsageError("tolerance_deg must be a finite number >= 0")
    started = time.perf_counter()
    points = points_array(points)
    triangles = triangles_array(triangles)
    segments = _lines_array(lines)
    n = len(points)

    report = Report(
        file=file, points=n, triangles=len(triangles), mode=mode, projection=projection, tolerance_deg=tolerance_deg
    )
    if given.ignored_cells:
        report.findings.append(ignored_cells_finding(given.ignored_cells))
    if projection == "height_field":
        report.findings.append(
            Finding.make("height_field", INFO, "3D height field (terrain): checked in its xy projection")
        )

    validation = validate(points, triangles, merge_duplicates=merge_duplicates, copy=False)  # only read
    report.findings.extend(validation.findings)
    if mode != "delaunay" and len(segments):
        bad = invalid_lines(segments, n)
        if len(bad):
            report.findings.append(invalid_constraints_finding(len(bad), n))
    mesh = validation.mesh
    if mesh is None or any(f.severity == ERROR for f in report.findings):
        report.valid = False
        report.seconds = time.perf_counter() - started
        return report

    record_coverage(report, validation)

    test = edge_test(mesh, signs=validation.halfedge_signs)
    checked = np.ones(len(test.halfedge), dtype=bool)
    if mode != "delaunay" and len(segments):
        keys = _constraint_keys(segments, validation.vertex_map, n)
        edge_keys = test.edges[:, 0] * n + test.edges[:, 1]
        constraint = np.isin(edge_keys, keys)
        checked = ~constraint if mode == "constrained" else checked  # conforming: constraints tested too
        # A constraint must be an edge of the mesh (interior or boundary).
        start, end = edge_endpoints(mesh.triangles)
        all_keys = np.unique(np.minimum(start, end) * n + np.maximum(start, end))
        missing = keys[~np.isin(keys, all_keys)]
        report.constrained_edges = int(np.count_nonzero(constraint))
        if len(missing):
            record_missing_constraints(report, missing, n)
    report.interior_edges = int(np.count_nonzero(checked))
    report.cocircular_edges = int(np.count_nonzero(checked & (test.sign == 0)))

    failing = np.flatnonzero(checked & (test.sign > 0))
    excess = angle_excess_deg(mesh, test.halfedge[failing])
    if tolerance_deg is not None:
        tolerated = excess <= tolerance_deg
        report.tolerated_edges = int(np.count_nonzero(tolerated))
        failing, excess = failing[~tolerated], excess[~tolerated]
    edges = test.endpoints(failing)
    order = np.lexsort((edges[:, 1], edges[:, 0]))
    failing, excess, edges = failing[order], excess[order], edges[order]
    opposite = test.opposites(failing)
    midpoint = edge_midpoints(mesh.points, edges[:, 0], edges[:, 1])
    report.non_delaunay_edges = [
        {"edge": e, "opposite": o, "angle_excess_deg": float(x), "location": loc}
        for e, o, x, loc in zip(edges.tolist(), opposite.tolist(), excess.tolist(), midpoint.tolist())
    ]
    kinds = "non-Delaunay edges"
    if mode == "conforming":
        kinds = record_non_gabriel(report, *non_gabriel_boundary_edges(mesh, tolerance_deg))
    conclude(report, mode, tolerance_deg, kinds)
    report.seconds = time.perf_counter() - started
    return report


def conclude(report: Report, mode: str, tolerance_deg: float | None, kinds: str = "non-Delaunay edges") -> None:
    """The last step of a verify: the ``tolerated_edges`` finding, and the verdict from the report's rows.

    ``kinds`` names what was tolerated in the finding's message. The
    distributed verify ends with it too, so both give the same verdict.
    """
    if report.tolerated_edges:
        report.findings.append(
            Finding.make(
                "tolerated_edges",
                INFO,
                f"{report.tolerated_edges} {kinds} accepted within {tolerance_deg} degrees",
                count=report.tolerated_edges,
            )
        )
    report.delaunay = (
        not report.non_delaunay_edges
        and not report.non_gabriel_boundary_edges
        and not report.unused_points
        and (mode != "delaunay" or report.boundary_is_convex_hull)
        and not report.missing_constraints
    )


def ignored_cells_finding(counts: dict[str, int]) -> Finding:
    """The warning that cells other than triangles and lines were left out, by kind and count."""
    kinds = ", ".join(f"{count} {kind}" for kind, count in sorted(counts.items()))
    return Finding.make(
        "ignored_cells",
        WARNING,
        f"cells other than triangles and lines were ignored: {kinds}",
        count=sum(counts.values()),
    )
