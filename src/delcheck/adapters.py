"""Triangulations as their users hold them: arrays, or other libraries' objects.

:func:`as_triangulation` turns whatever :func:`delcheck.verify` was given into
flat arrays. It recognises the objects by their attributes (duck typing) and
never imports scipy, meshio, trimesh or pyvista: an object of theirs exists
only if its package is already imported.

=====================================  ========================================
given                                  read as
=====================================  ========================================
``points, triangles``                  ``(n, 2)`` coordinates and ``(m, 3)``
                                       (or flat ``(3m,)``) vertex ids
``coords, triangles``, both 1-D        Delaunator's flat arrays:
                                       ``[x0, y0, x1, y1, ...]`` and
                                       ``[a0, b0, c0, a1, ...]``
``(points, triangles[, lines])``       one tuple of the above
a :class:`Triangulation`               itself
``scipy.spatial.Delaunay``             ``.points`` and ``.simplices`` (2-D only)
Triangle's dict                        ``"vertices"``, ``"triangles"``, and
                                       ``"segments"`` as constraints
``meshio.Mesh``                        ``.points``; its ``triangle`` cells, its
                                       ``line`` cells as constraints
``trimesh.Trimesh``                    ``.vertices`` and ``.faces``
pyvista ``PolyData``                   ``.points``; ``.faces`` (VTK's padded
                                       ``[3, a, b, c, ...]``), ``.lines`` as
                                       constraints (polylines split)
pyvista ``UnstructuredGrid``           ``.points``; ``.cells_dict`` triangles
                                       (VTK type 5) and lines (type 3)
=====================================  ========================================

3-D points (meshio, trimesh, pyvista) are checked in their xy projection, as
for files (:func:`delcheck.meshdata.project_to_plane`). Cells other than triangles
and lines are counted and reported, as for files.

>>> import numpy as np
>>> t = as_triangulation(np.array([0.0, 0.0, 1.0, 0.0, 0.0, 1.0]), [0, 1, 2])
>>> t.points.tolist(), t.triangles.tolist(), t.source
([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]], [[0, 1, 2]], 'flat coordinate and index arrays')
>>> t = as_triangulation({"vertices": [[0, 0], [1, 0], [0, 1]], "triangles": [[0, 1, 2]],
...                       "segments": [[0, 1]]})
>>> t.source, t.lines.tolist()
('Triangle dict', [[0, 1]])
>>> as_triangulation(object())
Traceback (most recent call last):
...
delcheck.errors.UsageError: cannot read a triangulation from an object of type object: ...
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .errors import ReadError, UsageError
from .meshdata import project_to_plane

__all__ = ["Triangulation", "as_triangulation"]

# VTK cell type ids (vtkCellType.h) of the cells a 2D mesh may hold, for the
# ignored-cells finding; the others are named by number.
_VTK_LINE, _VTK_POLY_LINE, _VTK_TRIANGLE = 3, 4, 5
_VTK_NAMES = {
    1: "vertex",
    2: "poly_vertex",
    3: "line",
    4: "poly_line",
    5: "triangle",
    6: "triangle_strip",
    7: "polygon",
    8: "pixel",
    9: "quad",
    10: "tetra",
    12: "hexahedron",
    13: "wedge",
    14: "pyramid",
}

_ACCEPTED = (
    "(points, triangles) arrays, flat Delaunator coords and triangles, scipy.spatial.Delaunay, "
    "a Triangle dict, meshio.Mesh, trimesh.Trimesh or a pyvista mesh"
)


@dataclass(frozen=True, eq=False)
class Triangulation:
    """A triangulation as flat arrays, ready for :func:`delcheck.verify`.

    Attributes
    ----------
    points : ndarray, shape (n, 2)
        The point set, every vertex used or not (plain arrays as given).
    triangles : ndarray of int, shape (m, 3)
    lines : ndarray of int, shape (k, 2), or None
        Constraint segments the object carries (or that were passed).
    projection : str or None
        ``"2d"``, ``"planar"`` or ``"height_field"`` for objects; None for
        plain arrays, whose caller says what they are.
    ignored_cells : dict of str to int
        Cells other than triangles and lines, by kind.
    source : str
        What the input was read as, for messages.
    """

    points: Any
    triangles: Any
    lines: Any = None
    projection: str | None = None
    ignored_cells: dict[str, int] = field(default_factory=dict)
    source: str = "arrays"


def as_triangulation(obj, triangles=None, lines=None) -> Triangulation:
    """Read a triangulation from arrays or from another library's object.

    Parameters
    ----------
    obj : array_like or triangulation object
        ``(n, 2)`` points, or Delaunator's flat ``[x0, y0, x1, y1, ...]``
        (with `triangles`); or, alone, one of the objects in the module's
        table, or a tuple ``(points, triangles[, lines])``.
    triangles : array_like of int, optional
        ``(m, 3)`` or flat vertex ids; only with arrays.
    lines : array_like of int, shape (k, 2), optional
        Constraint segments; refused when the object carries its own.

    Returns
    -------
    Triangulation

    Raises
    ------
    delcheck.errors.UsageError
        An object delcheck does not recognise, triangles given twice, or
        arrays of the wrong shape or type.
    """
    if isinstance(obj, Triangulation) and triangles is None and lines is None:
        return obj
    if triangles is not None:
        return _from_arrays(obj, triangles, lines)
    if isinstance(obj, tuple) and len(obj) in (2, 3):
        if lines is not None and len(obj) == 3:
            raise UsageError("lines given twice: in the tuple and as an argument")
        return _from_arrays(obj[0], obj[1], obj[2] if len(obj) == 3 else lines)
    if isinstance(obj, np.ndarray):
        raise UsageError(f"an array of shape {obj.shape} alone: pass verify(points, triangles)")
    if isinstance(obj, (str, os.PathLike)):
        raise UsageError(f"{str(obj)!r} is a path: delcheck.verify_file reads mesh files")
    if isinstance(obj, Mapping) and "vertices" in obj and "triangles" not in obj:
        raise UsageError("a Triangle dict without 'triangles': nothing to check")
    read = _reader_of(obj)
    if read is None:
        raise UsageError(
            f"cannot read a triangulation from an object of type {type(obj).__name__}: expected {_ACCEPTED}"
        )
    source, read = read
    try:
        points, tris, own_lines, ignored = read(obj)
    except ReadError as exc:
        raise UsageError(f"{source}: {exc}") from None
    if own_lines is not None and len(own_lines) and lines is not None:
        raise UsageError(f"lines given twice: the {source} has its own constraint segments")
    points = np.asarray(points)
    if points.ndim != 2 or points.shape[1] not in (2, 3) or points.dtype.kind not in "fiu":
        raise UsageError(
            f"{source}: points have shape {points.shape} and type {points.dtype}, "
            "expected numbers of shape (n, 2) or (n, 3)"
        )
    projection = project_to_plane(points)
    return Triangulation(
        projection.xy, tris, lines if lines is not None else own_lines, projection.kind, ignored, source
    )


def _from_arrays(points, triangles, lines) -> Triangulation:
    """Plain arrays, as given (no copy), but Delaunator's flat coordinates reshaped."""
    try:
        points, triangles = np.asarray(points), np.asarray(triangles)
    except (TypeError, ValueError) as exc:  # ragged rows
        raise UsageError(f"points and triangles must be arrays: {exc}") from None
    source = "arrays"
    if points.ndim == 1:
        if len(points) % 2:
            raise UsageError(f"flat coordinates have odd length {len(points)}: expected [x0, y0, x1, y1, ...]")
        points, source = points.reshape(-1, 2), "flat coordinate and index arrays"
    if triangles.ndim == 1 and triangles.size % 3:
        raise UsageError(f"flat triangles have length {triangles.size}, not a multiple of 3")
    if triangles.ndim == 1:
        triangles = triangles.reshape(-1, 3)
    return Triangulation(points, triangles, lines, None, {}, source)


def _reader_of(obj):
    """(source name, reader) for a recognised object, or None; order matters."""
    if isinstance(obj, Mapping):
        return ("Triangle dict", _read_triangle_dict) if "vertices" in obj and "triangles" in obj else None
    if _has(obj, "simplices", "points"):
        return "scipy.spatial.Delaunay", _read_scipy
    cells = getattr(obj, "cells", None)
    if _has(obj, "points") and isinstance(cells, (list, tuple)) and all(_has(c, "type", "data") for c in cells):
        return "meshio.Mesh", _read_meshio
    if _has(obj, "points", "faces") and np.ndim(obj.faces) == 1:
        return "pyvista PolyData", _read_vtk_polydata
    if _has(obj, "points", "cells_dict"):
        return "pyvista UnstructuredGrid", _read_vtk_grid
    if _has(obj, "vertices", "faces"):
        return "trimesh.Trimesh", _read_trimesh
    return None


def _has(obj, *names: str) -> bool:
    return all(hasattr(obj, name) for name in names)


def _index_array(data, width: int, kind: str) -> np.ndarray:
    from .io import _as_index_array  # the file readers' check: integers, (k, width)

    return _as_index_array(data, width, kind)


def _read_triangle_dict(d: Mapping):
    segments = d.get("segments")
    tris = np.asarray(d["triangles"])
    if tris.ndim == 2 and tris.shape[1] == 6:
        raise ReadError(
            "second-order triangles (6 nodes, Triangle's -o2): pass d['triangles'][:, :3] and the corner vertices"
        )
    return (
        d["vertices"],
        _index_array(tris, 3, "triangle"),
        None if segments is None else _index_array(segments, 2, "segment"),
        {},
    )


def _read_scipy(d):
    points, simplices = np.asarray(d.points), np.asarray(d.simplices)
    if points.ndim != 2 or points.shape[1] != 2:
        raise ReadError(f"points have shape {points.shape}: only a 2-D Delaunay triangulation is checked")
    return points, _index_array(simplices, 3, "simplex"), None, {}


def _read_meshio(mesh):
    from .io import _to_meshdata

    data = _to_meshdata(mesh, None, "meshio.Mesh")
    return data.points, data.triangles, data.lines, data.ignored_cells


def _read_trimesh(mesh):
    return mesh.vertices, _index_array(mesh.faces, 3, "face"), None, {}


def _padded_blocks(flat, kind: str) -> dict[int, np.ndarray]:
    """VTK's padded connectivity ``[k, i1..ik, k, ...]`` as ``{k: (c, k) ids}``."""
    flat = _index_array(np.asarray(flat).reshape(-1, 1), 1, kind).reshape(-1)
    if not len(flat):
        return {}
    k = int(flat[0])
    # One cell size throughout (all triangles, say): every header sits on the stride.
    if k >= 1 and len(flat) % (k + 1) == 0 and (flat[:: k + 1] == k).all():
        return {k: flat.reshape(-1, k + 1)[:, 1:]}
    cells: dict[int, list[np.ndarray]] = {}
    i = 0
    while i < len(flat):
        k = int(flat[i])
        if k < 1 or i + 1 + k > len(flat):
            raise ReadError(f"{kind} connectivity is not VTK's padded [k, i1..ik, ...] at position {i}")
        cells.setdefault(k, []).append(flat[i + 1 : i + 1 + k])
        i += 1 + k
    return {k: np.stack(c) for k, c in cells.items()}


def _read_vtk_polydata(mesh):
    ignored = {}
    faces = _padded_blocks(mesh.faces, "faces")
    for k, cells in faces.items():
        if k != 3:
            name = "quad" if k == 4 else "polygon"
            ignored[name] = ignored.get(name, 0) + len(cells)
    # A polyline of k points is its k - 1 consecutive segments.
    segments = [
        np.stack([c[:, :-1].reshape(-1), c[:, 1:].reshape(-1)], axis=1)
        for c in _padded_blocks(getattr(mesh, "lines", ()), "lines").values()
    ]
    for name, attribute in (("triangle_strip", "strips"), ("vertex", "verts")):
        count = sum(len(c) for c in _padded_blocks(getattr(mesh, attribute, ()), attribute).values())
        if count:
            ignored[name] = count
    return mesh.points, faces.get(3, np.zeros((0, 3), dtype=np.int64)), _stack(segments, 2), ignored


def _read_vtk_grid(mesh):
    triangles, segments, ignored = [], [], {}
    for cell_type, cells in mesh.cells_dict.items():
        cell_type = int(cell_type)
        if cell_type == _VTK_TRIANGLE:
            triangles.append(_index_array(cells, 3, "triangle"))
        elif cell_type == _VTK_LINE:
            segments.append(_index_array(cells, 2, "line"))
        elif cell_type == _VTK_POLY_LINE and np.ndim(cells) == 2:
            cells = _index_array(cells, np.shape(cells)[1], "poly_line")
            segments.append(np.stack([cells[:, :-1].reshape(-1), cells[:, 1:].reshape(-1)], axis=1))
        else:
            name = _VTK_NAMES.get(cell_type, f"vtk_cell_type_{cell_type}")
            ignored[name] = ignored.get(name, 0) + len(cells)
    return mesh.points, _stack(triangles, 3), _stack(segments, 2), ignored


def _stack(blocks: list[np.ndarray], width: int) -> np.ndarray:
    return np.concatenate(blocks) if blocks else np.zeros((0, width), dtype=np.int64)
