"""Assertions for the test suites of triangulators: plain ``assert``-style, no plugin.

Each takes what :func:`delcheck.verify` takes (arrays, ``scipy.spatial.Delaunay``,
a Triangle dict, ``meshio.Mesh``, ``trimesh.Trimesh``, a pyvista mesh, a tuple
``(points, triangles)``) and raises :class:`AssertionError` with a message that
names the finding codes and the first failing edges, vertices or triangles,
with their ids and their coordinates (``repr``, so they round-trip exactly).
The verdict is delcheck's exact one: no tolerance, no round-off.

>>> import numpy as np
>>> square = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])
>>> assert_delaunay(square, [[0, 1, 2], [0, 2, 3]])
>>> kite = np.array([[0.0, 0.0], [4.0, -1.0], [8.0, 0.0], [4.0, 1.0]])
>>> assert_delaunay(kite, [[0, 1, 2], [0, 2, 3]])
Traceback (most recent call last):
...
AssertionError: not Delaunay: 1 of 1 interior edges fail the empty-circle test
  edge 0-2: 0 (0.0, 0.0), 2 (8.0, 0.0); opposite 1 (4.0, -1.0), 3 (4.0, 1.0); angle excess 123.855 deg
"""

from __future__ import annotations

import numpy as np

__all__ = ["assert_delaunay", "assert_valid_triangulation"]

SHOWN = 5  # failing edges, vertices or triangles named in a message; the rest are counted


def assert_delaunay(obj, triangles=None, *, constrained: bool = False, conforming: bool = False) -> None:
    """Assert that a triangulation is exactly Delaunay.

    Parameters
    ----------
    obj : array_like or triangulation object
        Anything :func:`delcheck.verify` reads; with `triangles`, the points.
    triangles : array_like of int, optional
        With coordinate arrays, as for :func:`delcheck.verify`.
    constrained : bool
        Check a constrained Delaunay triangulation of the mesh's own domain:
        boundary edges and constraint segments (Triangle's ``segments``,
        meshio's and pyvista's line cells) are fixed.
    conforming : bool
        Passed to :func:`delcheck.verify` as ``conforming=True``: the
        finite-volume check (every boundary edge Gabriel too).

    Raises
    ------
    AssertionError
        When it is not a valid triangulation, or not Delaunay in that mode.
    delcheck.errors.UsageError
        For an object delcheck cannot read.

    Examples
    --------
    >>> from scipy.spatial import Delaunay
    >>> rng = np.random.default_rng(0)
    >>> assert_delaunay(Delaunay(rng.uniform(size=(50, 2))))
    """
    report, given = _verify(obj, triangles, mode="constrained" if constrained else "delaunay", conforming=conforming)
    if not report.valid:
        raise AssertionError(_invalid_message(report, given))
    if report.delaunay:
        return
    what = "constrained Delaunay" if constrained else "Delaunay"
    lines = []
    edges = report.non_delaunay_edges
    if edges:
        lines.append(f"{len(edges)} of {report.interior_edges} interior edges fail the empty-circle test")
    for row in edges[:SHOWN]:
        (i, j), (k, l) = row["edge"], row["opposite"]
        lines.append(
            f"  edge {i}-{j}: {_vertex(given, i)}, {_vertex(given, j)}; "
            f"opposite {_vertex(given, k)}, {_vertex(given, l)}; "
            f"angle excess {_degrees(row['angle_excess_deg'])}"
        )
    if len(edges) > SHOWN:
        lines.append(f"  ... and {len(edges) - SHOWN} more")
    for row in report.non_gabriel_boundary_edges[:SHOWN]:
        (i, j), opposite = row["edge"], np.atleast_1d(row["opposite"]).tolist()
        lines.append(
            f"  boundary edge {i}-{j} not Gabriel: {_vertex(given, i)}, {_vertex(given, j)}; "
            f"opposite {', '.join(_vertex(given, int(k)) for k in opposite)}; "
            f"angle {row['angle_deg']:.6g} deg"
        )
    if report.missing_constraints:
        shown = ", ".join(f"{i}-{j}" for i, j in report.missing_constraints[:SHOWN])
        lines.append(f"  constraints that are not edges: {shown}")
    for finding in report.findings:
        lines.append(_finding_line(finding, given))
    if not lines:  # pragma: no cover - a report that is valid, not Delaunay and says nothing why
        lines.append("no failing edge or finding was reported")
    raise AssertionError(f"not {what}: " + "\n".join(lines).lstrip())


def assert_valid_triangulation(obj, triangles=None) -> None:
    """Assert that the input is a valid triangulation (any triangulation, Delaunay or not).

    Valid means what ``delcheck verify`` calls valid (exit code other than 3):
    finite coordinates, ids in range, no degenerate, folded, overlapping or
    non-manifold triangles, no two used vertices at the same point.

    Parameters
    ----------
    obj : array_like or triangulation object
        Anything :func:`delcheck.verify` reads; with `triangles`, the points.
    triangles : array_like of int, optional

    Raises
    ------
    AssertionError
        Naming every error finding, with the first vertices and triangles involved.

    Examples
    --------
    >>> pts = np.array([[0.0, 0.0], [1.0, 0.0], [2.0, 0.0], [0.0, 1.0]])
    >>> assert_valid_triangulation(pts, [[0, 1, 3], [1, 2, 3]])
    >>> assert_valid_triangulation(pts, [[0, 1, 2], [0, 1, 3]])
    Traceback (most recent call last):
    ...
    AssertionError: not a valid triangulation
      zero_area_triangles (error): ...; triangles 0 [0 (0.0, 0.0), 1 (1.0, 0.0), 2 (2.0, 0.0)]
    """
    report, given = _verify(obj, triangles, mode="delaunay")
    if not report.valid:
        raise AssertionError(_invalid_message(report, given))


def _verify(obj, triangles, **options):
    from .adapters import as_triangulation
    from .check import verify

    given = as_triangulation(obj, triangles)
    return verify(given, **options), given


def _invalid_message(report, given) -> str:
    errors = [f for f in report.findings if f.severity == "error"] or report.findings
    return "not a valid triangulation\n" + "\n".join(_finding_line(f, given) for f in errors)


def _finding_line(finding, given) -> str:
    line = f"  {finding.code} ({finding.severity}): {finding.message}"
    if finding.vertices:
        line += "; vertices " + ", ".join(_vertex(given, v) for v in finding.vertices[:SHOWN])
        line += f" and {len(finding.vertices) - SHOWN} more" if len(finding.vertices) > SHOWN else ""
    if finding.triangles:
        line += "; triangles " + ", ".join(_triangle(given, t) for t in finding.triangles[:SHOWN])
        line += f" and {len(finding.triangles) - SHOWN} more" if len(finding.triangles) > SHOWN else ""
    return line


def _degrees(excess: float) -> str:
    # Nearly cocircular edges fail by less than float angles resolve; the exact test decided.
    return f"{excess:.6g} deg" if excess > 0 else "~0 deg (below float resolution)"


def _vertex(given, i: int) -> str:
    """``"i (x, y)"``, the coordinates exactly as floats' repr; just ``"i"`` for an id out of range."""
    xy = np.asarray(given.points)
    if not 0 <= i < len(xy):
        return str(i)
    return f"{i} ({float(xy[i, 0])!r}, {float(xy[i, 1])!r})"


def _triangle(given, t: int) -> str:
    """``"t [a (x, y), b (x, y), c (x, y)]"``."""
    tris = np.asarray(given.triangles).reshape(-1, 3)
    if not 0 <= t < len(tris):
        return str(t)
    return f"{t} [" + ", ".join(_vertex(given, int(v)) for v in tris[t]) + "]"
