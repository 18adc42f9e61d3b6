"""Meshes read by ranges: what a worker reads of a file it never holds whole.

A :class:`MeshSource` is built on the client from the file's header alone and
is small enough to ship with every task. Workers call
:meth:`MeshSource.points` and :meth:`MeshSource.triangles` on row ranges; both
memory-map the file, so reading a range touches only its pages, and gathering
coordinates by vertex id (the join of the edge test) reads only the pages of
the vertices asked for.

Two layouts are read this way:

* binary PLY (either byte order, as written by most LiDAR and TIN tools): the
  vertex element has fixed-size records; the face element is read by ranges
  when every face has 3 vertices. That is checked, not assumed: records are
  read at the stride of a triangle, and each one's count must be 3 (the first
  record whose count is not 3 is read at its true position, so a file with
  any other face is always caught), else :class:`~delcheck.errors.UsageError`.
* a directory holding ``points.npy`` ((n, 2) or (n, 3) floats) and
  ``triangles.npy`` ((m, 3) integers), memory-mapped.
"""

from __future__ import annotations

import os
from dataclasses import dataclass

import numpy as np

from ..errors import ReadError, UsageError

__all__ = ["MeshSource", "open_source"]

_NOT_RANGES = "use delcheck verify without --workers/--scheduler, which reads every format"


@dataclass(frozen=True)
class MeshSource:
    """Where a mesh's rows are in a file, from its header.

    Attributes
    ----------
    path : str
        The file (PLY) or directory (``points.npy`` and ``triangles.npy``).
    kind : str
        ``"ply"`` or ``"npy"``.
    n_points, n_triangles : int
    has_z : bool
        The points have a z coordinate (3-D: planar or a height field).
    vertex_dtype : numpy.dtype
        PLY: the structured dtype of one vertex record; npy: the points' dtype.
    vertex_offset : int
        Byte offset of the first vertex record (PLY) or of the points array (npy).
    face_dtype : numpy.dtype or None
        PLY: the structured dtype of one triangle record (``n``, ``v`` (3,));
        npy: the triangles' dtype.
    face_offset : int
    """

    path: str
    kind: str
    n_points: int
    n_triangles: int
    has_z: bool
    vertex_dtype: np.dtype
    vertex_offset: int
    face_dtype: np.dtype | None
    face_offset: int
    points_file: str = ""
    triangles_file: str = ""
    fortran_points: bool = False
    fortran_triangles: bool = False

    def points(self, start: int, stop: int) -> tuple[np.ndarray, np.ndarray | None]:
        """The xy coordinates (float64, (k, 2)) of points ``start:stop``, and their z (or None)."""
        if stop <= start:
            return np.zeros((0, 2)), (np.zeros(0) if self.has_z else None)
        records = self._vertex_map()[start:stop]
        return self._coordinates(records)

    def gather(self, ids: np.ndarray) -> np.ndarray:
        """The xy coordinates (float64, (k, 2)) of the points ``ids`` (any order, repeats allowed)."""
        if len(ids) == 0:
            return np.zeros((0, 2))
        # Sorted unique reads touch each page once, in file order.
        unique, back = np.unique(ids, return_inverse=True)
        xy, _ = self._coordinates(self._vertex_map()[unique])
        return xy[back.reshape(-1)]

    def rows(self, ids: np.ndarray) -> np.ndarray:
        """The xy coordinates (float64, (k, 2)) of the points ``ids`` (sorted and unique: pages read in order)."""
        if len(ids) == 0:
            return np.zeros((0, 2))
        return self._coordinates(self._vertex_map()[ids])[0]

    def triangles(self, start: int, stop: int) -> np.ndarray:
        """The vertex ids (int64, (k, 3)) of triangles ``start:stop``.

        Raises
        ------
        UsageError
            A PLY face in the range does not have 3 vertices.
        ReadError
            A vertex id that int64 cannot hold.
        """
        if stop <= start:
            return np.zeros((0, 3), dtype=np.int64)
        assert self.face_dtype is not None
        if self.kind == "ply":
            records = np.memmap(
                self.path, dtype=self.face_dtype, mode="r", offset=self.face_offset, shape=(self.n_triangles,)
            )[start:stop]
            counts = records["n"]
            wrong = np.flatnonzero(counts != 3)
            if len(wrong):
                raise UsageError(
                    f"face {start + int(wrong[0])} does not have 3 vertices: a PLY with other faces "
                    f"cannot be read by ranges ({_NOT_RANGES})"
                )
            values = np.asarray(records["v"])
        else:
            values = np.asarray(self._array(self.triangles_file, self.face_dtype, self.face_offset, 3)[start:stop])
        if values.dtype.kind == "u" and values.dtype.itemsize == 8 and len(values):
            if int(values.max()) > np.iinfo(np.int64).max:
                raise ReadError("vertex ids beyond int64")
        return values.astype(np.int64).reshape(-1, 3)

    def _vertex_map(self) -> np.ndarray:
        if self.kind == "ply":
            return np.memmap(
                self.path, dtype=self.vertex_dtype, mode="r", offset=self.vertex_offset, shape=(self.n_points,)
            )
        return self._array(self.points_file, self.vertex_dtype, self.vertex_offset, 3 if self.has_z else 2)

    def _array(self, path: str, dtype: np.dtype, offset: int, columns: int) -> np.ndarray:
        rows = self.n_points if path == self.points_file else self.n_triangles
        fortran = self.fortran_points if path == self.points_file else self.fortran_triangles
        return np.memmap(
            path, dtype=dtype, mode="r", offset=offset, shape=(rows, columns), order="F" if fortran else "C"
        )

    def _coordinates(self, records: np.ndarray) -> tuple[np.ndarray, np.ndarray | None]:
        if self.kind == "ply":
            xy = np.empty((len(records), 2), dtype=np.float64)
            xy[:, 0], xy[:, 1] = records["x"], records["y"]
            z = np.asarray(records["z"], dtype=np.float64) if self.has_z else None
            return xy, z
        xy = np.array(records[:, :2], dtype=np.float64, order="C")
        return xy, (np.asarray(records[:, 2], dtype=np.float64) if self.has_z else None)


def open_source(path: str | os.PathLike[str]) -> MeshSource:
    """Read the header of ``path`` (a binary PLY, or a directory with ``points.npy`` and ``triangles.npy``).

    Parameters
    ----------
    path : str or os.PathLike

    Returns
    -------
    MeshSource

    Raises
    ------
    ReadError
        A missing or truncated file, or a header that cannot be read.
    UsageError
        A file that cannot be read by ranges (ASCII PLY, other formats).
    """
    path = os.fspath(path)
    if os.path.isdir(path):
        return _open_npy(path)
    if not os.path.exists(path):
        raise ReadError("no such file")
    if not path.lower().endswith(".ply"):
        raise UsageError(f"only binary PLY and directories of .npy files are read by ranges ({_NOT_RANGES})")
    return _open_ply(path)


def _open_ply(path: str) -> MeshSource:
    from ..formats import _Unsupported
    from ..formats.ply import _BINARY_TYPES, _face_types, _parse_header

    try:
        with open(path, "rb") as f:
            header = _parse_header(f)
            size = os.fstat(f.fileno()).st_size
    except _Unsupported as e:
        raise ReadError(f"not a PLY file delcheck reads by ranges ({e})") from None
    except OSError as e:
        raise ReadError(f"{e.strerror or e}") from None
    if header.encoding == "ascii":
        raise UsageError(f"an ASCII PLY cannot be read by ranges ({_NOT_RANGES})")
    order = header.encoding
    try:
        vdtype = np.dtype([(name, order + _BINARY_TYPES[fmt]) for fmt, name in header.vertex_props])
        types = _face_types(header, _BINARY_TYPES, order)
    except (KeyError, _Unsupported):
        raise ReadError("a PLY property type delcheck does not read") from None
    if not {"x", "y", "z"} <= set(vdtype.names or ()):
        raise ReadError("the PLY vertices have no x, y, z")
    face_offset = header.data_start + header.n_verts * vdtype.itemsize
    n_faces = header.n_faces if types is not None else 0
    fdtype = None
    if types is not None:
        ct, it = types
        unsigned_count = np.dtype(f"{order}u{ct.itemsize}")
        fdtype = np.dtype([("n", unsigned_count), ("v", it, (3,))])
    needed = face_offset + n_faces * (fdtype.itemsize if fdtype is not None else 0)
    if size < needed:
        raise ReadError("the header declares more vertices or faces than the file holds (truncated file?)")
    return MeshSource(
        path=path,
        kind="ply",
        n_points=header.n_verts,
        n_triangles=n_faces,
        has_z=True,
        vertex_dtype=vdtype,
        vertex_offset=header.data_start,
        face_dtype=fdtype,
        face_offset=face_offset,
    )


def _npy_header(path: str) -> tuple[tuple[int, ...], bool, np.dtype, int]:
    try:
        with open(path, "rb") as f:
            version = np.lib.format.read_magic(f)
            read_header = (
                np.lib.format.read_array_header_1_0 if version == (1, 0) else np.lib.format.read_array_header_2_0
            )
            shape, fortran, dtype = read_header(f)
            return shape, fortran, dtype, f.tell()
    except OSError as e:
        raise ReadError(f"{e.strerror or e}") from None
    except ValueError as e:
        raise ReadError(f"not a .npy file ({e})") from None


def _open_npy(path: str) -> MeshSource:
    points_file, triangles_file = os.path.join(path, "points.npy"), os.path.join(path, "triangles.npy")
    if not os.path.exists(points_file) or not os.path.exists(triangles_file):
        raise ReadError("a directory read by ranges holds points.npy and triangles.npy")
    if os.path.exists(os.path.join(path, "lines.npy")):
        raise UsageError(f"constraint lines are not checked by the distributed verify ({_NOT_RANGES})")
    pshape, pfortran, pdtype, poffset = _npy_header(points_file)
    tshape, tfortran, tdtype, toffset = _npy_header(triangles_file)
    if len(pshape) != 2 or pshape[1] not in (2, 3) or pdtype.kind not in "fiu" or pdtype.hasobject:
        raise ReadError(f"points.npy: points must be numbers of shape (n, 2) or (n, 3), not {pshape} {pdtype}")
    if len(tshape) != 2 or tshape[1] != 3 or tdtype.kind not in "iu":
        raise ReadError(f"triangles.npy: triangles must be integers of shape (m, 3), not {tshape} {tdtype}")
    return MeshSource(
        path=path,
        kind="npy",
        n_points=int(pshape[0]),
        n_triangles=int(tshape[0]),
        has_z=pshape[1] == 3,
        vertex_dtype=pdtype,
        vertex_offset=poffset,
        face_dtype=tdtype,
        face_offset=toffset,
        points_file=points_file,
        triangles_file=triangles_file,
        fortran_points=bool(pfortran),
        fortran_triangles=bool(tfortran),
    )
