"""Meshes read by row ranges: what a worker reads of a file it never holds whole.

A :class:`MeshSource` is built on the client from the file's header alone and
is small enough to ship with every task. Workers call
:meth:`MeshSource.points`, :meth:`MeshSource.triangles` and
:meth:`MeshSource.lines` on row ranges; each is one byte-range read (two or
three for a Fortran-ordered array) through fsspec, so a local path, ``file://``,
``s3://``, ``gs://`` or any other file system fsspec knows is read the same
way, and no read needs anything but a contiguous range.

Two layouts are read this way:

* binary PLY (either byte order, as written by most LiDAR and TIN tools): the
  vertex element has fixed-size records; the face element is read by ranges
  when every face has 3 vertices. That is checked, not assumed: records are
  read at the stride of a triangle, and each one's count must be 3 (the first
  record whose count is not 3 is read at its true position, so a file with
  any other face is always caught), else :class:`~delcheck.errors.UsageError`.
* a directory holding ``points.npy`` ((n, 2) or (n, 3) numbers),
  ``triangles.npy`` ((m, 3) integers) and, optionally, ``lines.npy``
  ((k, 2) integers: constraint segments).
"""

from __future__ import annotations

import io
import os
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..errors import DelcheckError, ReadError, UsageError
from ..formats import npy

__all__ = ["MeshSource", "open_source"]

_NOT_RANGES = "use delcheck verify without --workers/--scheduler, which reads every format"
_HEADER_BLOCK = 1 << 16  # the block a header is read in: a remote file is not fetched whole for it


@dataclass(frozen=True)
class Array:
    """Where an array's rows are: a file of the source's file system, and the layout of its rows."""

    file: str
    dtype: np.dtype
    offset: int
    rows: int
    columns: int  # 0: structured records (PLY), read whole
    fortran: bool = False

    def read(self, fs: Any, start: int, stop: int) -> np.ndarray:
        """Rows ``start:stop`` (0 <= start <= stop <= rows), by one byte range per stored column block."""
        item = self.dtype.itemsize
        if not self.fortran or self.columns == 0:
            width = item * max(self.columns, 1)
            data = _read_range(fs, self.file, self.offset + start * width, self.offset + stop * width)
            values = np.frombuffer(data, dtype=self.dtype)
            return values if self.columns == 0 else values.reshape(-1, self.columns)
        out = np.empty((stop - start, self.columns), dtype=self.dtype)
        for column in range(self.columns):  # column-major: each column's rows are contiguous
            first = self.offset + (column * self.rows + start) * item
            out[:, column] = np.frombuffer(_read_range(fs, self.file, first, first + (stop - start) * item), self.dtype)
        return out

    @property
    def end(self) -> int:
        """The byte just past the array."""
        return self.offset + self.rows * self.dtype.itemsize * max(self.columns, 1)

    @property
    def header(self) -> npy.Header:
        """A 2-D array's header, as :mod:`delcheck.formats.npy` checks it."""
        return npy.Header(os.path.basename(self.file), self.dtype, self.rows, self.columns, self.fortran, self.offset)


def _read_range(fs: Any, file: str, start: int, end: int) -> bytes:
    if end <= start:
        return b""
    data = fs.cat_file(file, start=start, end=end)
    if len(data) != end - start:
        raise ReadError(f"{file}: {len(data)} bytes where {end - start} were expected (truncated file?)")
    return data


@dataclass(frozen=True)
class MeshSource:
    """Where a mesh's rows are in a file, from its header.

    Attributes
    ----------
    path : str
        The file (PLY) or directory (``points.npy``, ``triangles.npy``), as given.
    fs : fsspec.AbstractFileSystem
        The file system it is on (pickled with its options to every worker).
    kind : str
        ``"ply"`` or ``"npy"``.
    n_points, n_triangles, n_lines : int
    has_z : bool
        The points have a z coordinate (3-D: planar or a height field).
    vertices, faces, segments : Array
        PLY: the vertex records and the triangle records (``n``, ``v`` (3,));
        npy: the three arrays. ``faces`` is None for a PLY without faces,
        ``segments`` None without ``lines.npy``.
    """

    path: str
    fs: Any
    kind: str
    n_points: int
    n_triangles: int
    has_z: bool
    vertices: Array
    faces: Array | None
    segments: Array | None = None

    @property
    def n_lines(self) -> int:
        return 0 if self.segments is None else self.segments.rows

    def points(self, start: int, stop: int) -> tuple[np.ndarray, np.ndarray | None]:
        """The xy coordinates (float64, (k, 2)) of points ``start:stop``, and their z (or None)."""
        if stop <= start:
            return np.zeros((0, 2)), (np.zeros(0) if self.has_z else None)
        records = self.vertices.read(self.fs, start, stop)
        if self.kind == "ply":
            xy = np.empty((len(records), 2), dtype=np.float64)
            xy[:, 0], xy[:, 1] = records["x"], records["y"]
            return xy, np.asarray(records["z"], dtype=np.float64)
        xy = np.array(records[:, :2], dtype=np.float64, order="C")
        return xy, (np.asarray(records[:, 2], dtype=np.float64) if self.has_z else None)

    def triangles(self, start: int, stop: int) -> np.ndarray:
        """The vertex ids (int64, (k, 3)) of triangles ``start:stop``.

        Raises
        ------
        UsageError
            A PLY face in the range does not have 3 vertices.
        ReadError
            A vertex id that int64 cannot hold.
        """
        if stop <= start or self.faces is None:
            return np.zeros((0, 3), dtype=np.int64)
        records = self.faces.read(self.fs, start, stop)
        if self.kind == "ply":
            wrong = np.flatnonzero(records["n"] != 3)
            if len(wrong):
                raise UsageError(
                    f"face {start + int(wrong[0])} does not have 3 vertices: a PLY with other faces "
                    f"cannot be read by ranges ({_NOT_RANGES})"
                )
            records = records["v"]
        return _as_ids(records, 3, self.faces.file)

    def lines(self, start: int, stop: int) -> np.ndarray:
        """The vertex ids (int64, (k, 2)) of constraint segments ``start:stop`` (none without ``lines.npy``)."""
        if stop <= start or self.segments is None:
            return np.zeros((0, 2), dtype=np.int64)
        return _as_ids(self.segments.read(self.fs, start, stop), 2, self.segments.file)


def _as_ids(values: np.ndarray, width: int, file: str) -> np.ndarray:
    return npy.as_ids(values, os.path.basename(file)).reshape(-1, width)


def open_source(path: str | os.PathLike[str], storage_options: dict | None = None) -> MeshSource:
    """Read the header of ``path``: a binary PLY, or a directory with ``points.npy`` and ``triangles.npy``.

    Parameters
    ----------
    path : str or os.PathLike
        A local path or an fsspec URL (``file://``, ``s3://bucket/terrain.ply``, ...).
    storage_options : dict, optional
        Options of the URL's file system (credentials, an endpoint), as for
        ``fsspec.open``; the workers get them with every task.

    Returns
    -------
    MeshSource

    Raises
    ------
    ReadError
        A missing or truncated file, or a header that cannot be read.
    UsageError
        A file that cannot be read by ranges (ASCII PLY, other formats), or a
        URL whose file system is unknown or not installed.
    """
    import fsspec

    url = os.fspath(path)
    try:
        fs, root = fsspec.core.url_to_fs(url, **(storage_options or {}))
    except (ImportError, ValueError) as e:  # an unknown protocol, or its package not installed
        raise UsageError(f"cannot open it: {e}") from None
    try:
        if fs.isdir(root):
            return _open_npy(url, fs, root)
        if not fs.exists(root):
            raise ReadError("no such file")
        if not root.lower().endswith(".ply"):
            raise UsageError(f"only binary PLY and directories of .npy files are read by ranges ({_NOT_RANGES})")
        return _open_ply(url, fs, root)
    except FileNotFoundError:
        raise ReadError("no such file") from None
    except PermissionError as e:
        raise ReadError(f"permission denied ({e})") from None
    except OSError as e:
        raise ReadError(f"{e.strerror or e}") from None
    except DelcheckError:
        raise
    except Exception as e:
        if type(e).__module__.partition(".")[0] in ("builtins", "numpy", "delcheck"):
            raise  # a bug here, not the file's: the CLI's internal error
        # The file system's own errors (botocore's missing credentials, an unreachable endpoint, ...).
        raise ReadError(f"cannot be read ({type(e).__name__}: {e})") from None


def _open_ply(url: str, fs: Any, file: str) -> MeshSource:
    from ..formats import _Unsupported
    from ..formats.ply import _BINARY_TYPES, _face_types, _parse_header

    try:
        with fs.open(file, "rb", block_size=_HEADER_BLOCK) as f:
            header = _parse_header(io.BufferedReader(f))  # readline(size), which fsspec's files lack
        size = fs.size(file)
    except _Unsupported as e:
        raise ReadError(f"not a PLY file delcheck reads by ranges ({e})") from None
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
    vertices = Array(file, vdtype, header.data_start, header.n_verts, 0)
    faces = None
    if types is not None:
        count_type, index_type = types
        fdtype = np.dtype([("n", np.dtype(f"{order}u{count_type.itemsize}")), ("v", index_type, (3,))])
        faces = Array(file, fdtype, vertices.end, header.n_faces, 0)
    if size < (faces or vertices).end:
        raise ReadError(
            "the file is shorter than its header's vertices and triangles: truncated, or faces that are not "
            f"all triangles ({_NOT_RANGES})"
        )
    return MeshSource(
        path=url,
        fs=fs,
        kind="ply",
        n_points=header.n_verts,
        n_triangles=0 if faces is None else faces.rows,
        has_z=True,
        vertices=vertices,
        faces=faces,
    )


def _npy_array(fs: Any, file: str) -> Array:
    """Where the rows of the .npy ``file`` are, from its header (:func:`delcheck.formats.npy.read_header`)."""
    with fs.open(file, "rb", block_size=_HEADER_BLOCK) as f:
        header = npy.read_header(f, os.path.basename(file), fs.size(file))
    return Array(file, header.dtype, header.offset, header.rows, header.columns, header.fortran)


def _open_npy(url: str, fs: Any, root: str) -> MeshSource:
    points_file, triangles_file, lines_file = (
        f"{root.rstrip('/')}/{name}" for name in (npy.POINTS, npy.TRIANGLES, npy.LINES)
    )
    for file, name in ((points_file, npy.POINTS), (triangles_file, npy.TRIANGLES)):
        if not fs.exists(file):
            raise npy.missing_file(name)
    points = _npy_array(fs, points_file)
    triangles = _npy_array(fs, triangles_file)
    segments = _npy_array(fs, lines_file) if fs.exists(lines_file) else None
    npy.check_arrays(points.header, triangles.header, None if segments is None else segments.header)
    return MeshSource(
        path=url,
        fs=fs,
        kind="npy",
        n_points=points.rows,
        n_triangles=triangles.rows,
        has_z=points.columns == 3,
        vertices=points,
        faces=triangles,
        segments=segments,
    )
