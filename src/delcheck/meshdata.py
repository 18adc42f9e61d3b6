"""The mesh as read from a file, and the plane a Delaunay check runs on.

A leaf module: :mod:`delcheck.io` and every reader in :mod:`delcheck.formats`
build a :class:`MeshData`, and :func:`project_to_plane` gives the 2D
coordinates the check, the plots and repair work on. :func:`points_array` and
:func:`triangles_array` hold the shape contract of the arrays every public
function takes: a badly shaped array is a :class:`~delcheck.errors.UsageError`
(exit 2), never a numpy error. It imports nothing of delcheck but
:mod:`delcheck.errors`.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .errors import UsageError

__all__ = ["MeshData", "Projection", "project_to_plane", "points_array", "triangles_array"]


@dataclass
class MeshData:
    """A mesh as read from a file: flat arrays, nothing validated.

    Attributes
    ----------
    path : str or None
        The path it was read from.
    points : ndarray of float64, shape (n, d), d = 2 or 3
        The file's vertex coordinates, exactly, in file order. Non-finite values
        are kept.
    triangles : ndarray of int64, shape (m, 3)
        All ``triangle`` cells, concatenated in file order; indices as stored
        (0-based after meshio's conversion), not checked against ``n``.
    lines : ndarray of int64, shape (k, 2)
        All ``line`` cells (constraint segments), concatenated in file order.
    ignored_cells : dict of str to int
        Number of cells of every other type present (``quad``, ``polygon``,
        ``vertex``, ``tetra``, ...); these are not used.
    point_data : dict of str to ndarray
        Per-vertex arrays, each of length n.
    triangle_data : dict of str to ndarray
        Per-triangle arrays aligned with `triangles`; only the cell data that
        exists, with a matching length, for every triangle block.
    line_data : dict of str to ndarray
        Per-line arrays aligned with `lines` (Triangle's segment markers).
    file_format : str or None
        The meshio format name the file was read as.
    """

    path: str | None
    points: np.ndarray
    triangles: np.ndarray
    lines: np.ndarray
    ignored_cells: dict[str, int] = field(default_factory=dict)
    point_data: dict[str, np.ndarray] = field(default_factory=dict)
    triangle_data: dict[str, np.ndarray] = field(default_factory=dict)
    file_format: str | None = None
    line_data: dict[str, np.ndarray] = field(default_factory=dict)


@dataclass(frozen=True, eq=False)
class Projection:
    """The plane coordinates a Delaunay check runs on.

    Attributes
    ----------
    xy : ndarray of float64, shape (n, 2)
        A C-contiguous copy of the first two coordinates.
    kind : str
        ``"2d"`` if the points had two coordinates, ``"planar"`` if they had
        three with every z equal (so the projection loses nothing),
        ``"height_field"`` if z varies (a terrain: checked in the xy projection).
    """

    xy: np.ndarray
    kind: str


def project_to_plane(points: np.ndarray) -> Projection:
    """Project points to the xy plane and say what the projection means.

    Parameters
    ----------
    points : array_like of float, shape (n, 2) or (n, 3)

    Returns
    -------
    Projection

    Raises
    ------
    UsageError
        If `points` is not of shape (n, 2) or (n, 3).

    Notes
    -----
    z values are compared exactly; a NaN z makes the points a height field
    (non-finite coordinates are reported by validation, not here).

    Examples
    --------
    >>> project_to_plane(np.array([[0.0, 1.0], [2.0, 3.0]])).kind
    '2d'
    >>> project_to_plane(np.array([[0.0, 1.0, 5.0], [2.0, 3.0, 5.0]])).kind
    'planar'
    >>> p = project_to_plane(np.array([[0.0, 1.0, 5.0], [2.0, 3.0, 7.0]]))
    >>> p.kind, p.xy.tolist()
    ('height_field', [[0.0, 1.0], [2.0, 3.0]])
    """
    pts = points_array(points, dims=(2, 3), dtype=None)
    xy = np.array(pts[:, :2], dtype=np.float64, order="C", copy=True)
    if pts.shape[1] == 2:
        kind = "2d"
    else:
        z = pts[:, 2]
        kind = "planar" if len(z) == 0 or bool(np.all(z == z[0])) else "height_field"
    return Projection(xy=xy, kind=kind)


def points_array(points, *, dims: tuple[int, ...] = (2,), dtype: type | None = np.float64) -> np.ndarray:
    """``points`` as an array of shape (n, d), d in `dims`, of `dtype` (None: as given, numbers only).

    No copy when `points` already is one.

    Raises
    ------
    UsageError
        For anything else: another shape, text, ragged rows.

    Examples
    --------
    >>> points_array([[0, 1], [2, 3]]).dtype
    dtype('float64')
    >>> points_array(np.zeros((4, 3)))
    Traceback (most recent call last):
    ...
    delcheck.errors.UsageError: points must have shape (n, 2), not (4, 3)
    """
    shapes = " or ".join(f"(n, {d})" for d in dims)
    try:
        pts = np.asarray(points, dtype=dtype)
    except (TypeError, ValueError) as exc:
        raise UsageError(f"points must be numbers of shape {shapes}: {exc}") from None
    if pts.dtype.kind not in "fiu":
        raise UsageError(f"points must be numbers of shape {shapes}, not {pts.dtype}")
    if pts.ndim != 2 or pts.shape[1] not in dims:
        raise UsageError(f"points must have shape {shapes}, not {pts.shape}")
    return pts


def triangles_array(triangles, *, what: str = "triangles") -> np.ndarray:
    """``triangles`` as integer vertex ids of shape (m, 3); Delaunator's flat (3m,) is reshaped.

    The dtype is kept (no copy when it is already such an array); an empty
    input gives int64 of shape (0, 3). Ids are not checked against the points.

    Raises
    ------
    UsageError
        For another shape or non-integer values.

    Examples
    --------
    >>> triangles_array([0, 1, 2, 0, 2, 3]).tolist()
    [[0, 1, 2], [0, 2, 3]]
    >>> triangles_array([[0, 1, 2, 3]])
    Traceback (most recent call last):
    ...
    delcheck.errors.UsageError: triangles must have shape (m, 3) or (3m,), not (1, 4)
    """
    try:
        tris = np.asarray(triangles)
    except (TypeError, ValueError) as exc:
        raise UsageError(f"{what} must be integer vertex ids of shape (m, 3): {exc}") from None
    if tris.size == 0:
        return np.zeros((0, 3), dtype=np.int64)
    if tris.dtype.kind not in "iu":
        raise UsageError(f"{what} must be integer vertex ids, not {tris.dtype}")
    if tris.ndim == 1 and tris.size % 3 == 0:
        tris = tris.reshape(-1, 3)
    if tris.ndim != 2 or tris.shape[1] != 3:
        raise UsageError(f"{what} must have shape (m, 3) or (3m,), not {tris.shape}")
    return tris
