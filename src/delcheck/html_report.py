"""The interactive report: one self-contained HTML file (``delcheck plot FILE report.html``).

The file holds the page (``report_template.html``, shipped with the package:
its JavaScript is delcheck's own, inline) and the mesh as base64 blocks of
little-endian binary arrays, so it opens offline, from a CI artifact, with
nothing fetched. The page pans and zooms from the whole mesh to single
edges: far out it draws the counts per cell computed here
(:func:`delcheck.plot_aggregate.cell_counts`), close in the real edges.

What the page shows is decided here, exactly, by the check: the page only
draws (it computes circumcircles and stars for display, from these arrays).
"""

from __future__ import annotations

import base64
import json
from importlib import resources
from operator import itemgetter
from pathlib import Path

import numpy as np

from .errors import InvalidMeshError, UsageError

__all__ = ["report_payload", "render_report", "write_report", "DENSITY_CELLS", "TEMPLATE"]

#: Cells along the longer side of the density grids the page draws far out.
DENSITY_CELLS = 1024
TEMPLATE = "report_template.html"
#: Vertex and triangle ids listed per finding in the page's table (the count is always the full one).
_FINDING_IDS = 500


def _u32(a) -> np.ndarray:
    """Ids as little-endian uint32; -1 (none) becomes 0xFFFFFFFF, which the page reads as none."""
    return np.ascontiguousarray(np.asarray(a, dtype=np.int64).reshape(-1) & 0xFFFFFFFF, dtype="<u4")


def _in_range(pairs, n: int) -> np.ndarray:
    pairs = np.zeros((0, 2), dtype=np.int64) if pairs is None else np.asarray(pairs, dtype=np.int64).reshape(-1, 2)
    return pairs[((pairs >= 0) & (pairs < n)).all(axis=1)]


def _boundary_edges(triangles: np.ndarray, n: int) -> np.ndarray:
    """Edges used by exactly one triangle, as vertex pairs (a valid mesh's boundary)."""
    from .mesh import edge_endpoints, pair_halfedges

    pairing = pair_halfedges(triangles, n)
    start, end = edge_endpoints(triangles)
    lone = pairing.halfedges < 0
    rows = np.stack([start[lone], end[lone]], axis=1)
    if len(pairing.non_manifold):  # edges of more than two triangles are no boundary
        key = np.minimum(rows[:, 0], rows[:, 1]) * np.int64(n) + np.maximum(rows[:, 0], rows[:, 1])
        multi = pairing.non_manifold[:, 0] * np.int64(n) + pairing.non_manifold[:, 1]
        rows = rows[~np.isin(key, multi)]
    return rows


def report_payload(points, triangles, report, *, lines=None, repaired_triangles=None, title=None, method="exact"):
    """What the page needs: a JSON-able description and named little-endian arrays.

    Parameters
    ----------
    points : array_like of float64, shape (n, 2)
    triangles : array_like of int, shape (m, 3)
    report : delcheck.report.Report
        The check of this mesh: its non-Delaunay edges (worst angle excess
        first in the page's table), unused points and findings.
    lines : array_like of int, shape (k, 2), optional
        Constraint segments (line cells), a layer of their own.
    repaired_triangles : array_like of int, shape (m', 3), optional
        The repair of the mesh: its edges that are not input edges are a layer.
    title : str, optional
    method : {"exact", "paper"}
        Which check made ``report``: the page says that the opposite vertex
        violates the circumcircle only for the exact check.

    Returns
    -------
    meta : dict
    blobs : dict of str to ndarray

    Raises
    ------
    delcheck.errors.InvalidMeshError
        Triangles use vertex ids outside the points.
    """
    from .check import edge_midpoints
    from .plot_aggregate import cell_counts, grid_shape, new_edges, report_column

    xy = np.ascontiguousarray(np.asarray(points, dtype=np.float64)[:, :2], dtype="<f8")
    n = len(xy)
    tris = np.asarray(triangles, dtype=np.int64).reshape(-1, 3)
    if len(tris) and ((tris < 0) | (tris >= n)).any():
        raise InvalidMeshError(f"triangles use vertex ids outside [0, {n})")
    finite = np.isfinite(xy).all(axis=1)
    shown = xy[finite] if finite.any() else np.zeros((1, 2))
    bounds = [float(shown[:, 0].min()), float(shown[:, 1].min()), float(shown[:, 0].max()), float(shown[:, 1].max())]
    if bounds[2] == bounds[0] or bounds[3] == bounds[1]:  # a single point or a line: some extent to show
        pad = max(1.0, abs(bounds[0]), abs(bounds[1])) * 0.5
        bounds = [bounds[0] - pad, bounds[1] - pad, bounds[2] + pad, bounds[3] + pad]

    rows = report.non_delaunay_edges
    if all(len(r["opposite"]) == 2 for r in rows):
        opposite = report_column(rows, "opposite")
    else:  # the paper's method also flags boundary edges, with one opposite vertex: -1 stands for none
        opposite = np.array([(r["opposite"] + [-1, -1])[:2] for r in rows], dtype=np.int64).reshape(-1, 2)
    bad = np.concatenate([report_column(rows, "edge"), opposite], axis=1)
    excess = np.fromiter(map(itemgetter("angle_excess_deg"), rows), dtype=np.float64, count=len(rows))
    order = np.argsort(-excess, kind="stable")  # worst first
    bad, excess = bad[order], excess[order]

    # About one point per cell (a million points: 1000 x 1000 cells), so that far out a cell is a pixel or so.
    shape = grid_shape(bounds, int(np.clip(np.sqrt(n), 64, DENSITY_CELLS)))
    mesh_density = cell_counts(xy, bounds, shape)
    bad_density = (
        cell_counts(edge_midpoints(xy, bad[:, 0], bad[:, 1]), bounds, shape)
        if len(bad)
        else np.zeros(shape, dtype=np.int64)
    )

    blobs = {
        "points": xy.reshape(-1),
        "triangles": _u32(tris),
        "bad": _u32(bad),
        "excess": excess.astype("<f4"),
        "boundary": _u32(_boundary_edges(tris, n)) if len(tris) else _u32([]),
        "constraints": _u32(_in_range(lines, n)),
        "unused": _u32(report.unused_points),
        "repaired": _u32(
            new_edges(tris, np.asarray(repaired_triangles, dtype=np.int64).reshape(-1, 3), n)
            if repaired_triangles is not None
            else []
        ),
        "density_mesh": np.minimum(mesh_density, 65535).astype("<u2").reshape(-1),
        "density_bad": np.minimum(bad_density, 65535).astype("<u2").reshape(-1),
    }
    findings = [
        {
            "code": f.code,
            "severity": f.severity,
            "message": f.message,
            "count": f.count,
            "vertices": f.vertices[:_FINDING_IDS],
            "triangles": f.triangles[:_FINDING_IDS],
        }
        for f in report.findings
    ]
    if not report.valid:
        verdict = "not a valid triangulation"
    elif report.delaunay:
        verdict = "Delaunay"
    else:
        verdict = f"not Delaunay: {len(rows)} non-Delaunay edges"
    meta = {
        "title": title or (report.file or "mesh"),
        "file": report.file,
        "verdict": verdict,
        "valid": report.valid,
        "points": n,
        "triangles": len(tris),
        "bounds": bounds,
        "density": {"rows": shape[0], "cols": shape[1]},
        "findings": findings,
        "repaired": repaired_triangles is not None,
        "method": method,
        "max_bad_density": int(bad_density.max()) if len(bad) else 0,
    }
    return meta, blobs


def _template() -> str:
    return resources.files("delcheck").joinpath(TEMPLATE).read_text(encoding="utf-8")


def render_report(meta: dict, blobs: dict) -> bytes:
    """The HTML page for :func:`report_payload`'s output, as UTF-8 bytes."""
    page = _template()
    # "</" would end the <script> element the JSON sits in.
    meta_json = json.dumps(meta, separators=(",", ":"), allow_nan=False).replace("</", "<\\/")
    parts = []
    for name, array in blobs.items():
        data = base64.b64encode(np.ascontiguousarray(array).tobytes()).decode("ascii")
        parts.append(
            f'<script type="application/octet-stream" id="blob-{name}" data-dtype="{array.dtype.str}">{data}</script>'
        )
    head, rest = page.split("/*DELCHECK_META*/", 1)
    middle, tail = rest.split("<!--DELCHECK_BLOBS-->", 1)
    return (head + meta_json + middle + "\n".join(parts) + tail).encode("utf-8")


def write_report(
    out_path, points, triangles, report, *, lines=None, repaired_triangles=None, title=None, method="exact"
) -> Path:
    """Write the interactive report of a checked mesh to one HTML file, atomically.

    Parameters
    ----------
    out_path : str or os.PathLike
        Ends in ``.html`` (or ``.htm``).
    points, triangles, report, lines, repaired_triangles, title, method
        As for :func:`report_payload`.

    Returns
    -------
    pathlib.Path

    Raises
    ------
    delcheck.errors.UsageError
        ``out_path`` does not end in .html.
    delcheck.errors.InvalidMeshError
        Triangles use vertex ids outside the points.
    delcheck.errors.WriteError
        The file cannot be written.
    """
    from .io import write_atomic

    out = Path(out_path)
    if out.suffix.lower() not in (".html", ".htm"):
        raise UsageError(f"an HTML report needs a .html name, not {str(out)!r}")
    page = render_report(
        *report_payload(
            points, triangles, report, lines=lines, repaired_triangles=repaired_triangles, title=title, method=method
        )
    )
    return write_atomic(out, lambda handle: handle.write(page))
