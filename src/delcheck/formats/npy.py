"""A directory of ``.npy`` arrays: ``points.npy``, ``triangles.npy`` and, optionally, ``lines.npy``.

The layout a numpy pipeline writes with :func:`numpy.save` and the one the
distributed verify reads by row ranges (:mod:`delcheck.distributed.readers`):

* ``points.npy``: numbers of shape (n, 2) or (n, 3), any integer or float type;
* ``triangles.npy``: integers of shape (m, 3), 0-based vertex ids;
* ``lines.npy`` (optional): integers of shape (k, 2), constraint segments.

This module is the one home of the layout: the file names, the header parse
(numpy's own :func:`numpy.lib.format.read_magic` and ``read_array_header_*``,
on any binary file object, so that fsspec files are parsed by the same code)
and the shape and type checks. :func:`read` reads the whole directory into a
:class:`~delcheck.meshdata.MeshData` (as for a mesh file; ``file_format`` is
``"npy"``); the distributed readers take :func:`read_header` and
:func:`check_arrays` and read the rows themselves.

No pickle is ever loaded: an object or structured array, a wrong shape, a
truncated file or a missing ``triangles.npy`` is a
:class:`~delcheck.errors.ReadError` naming the file. Arrays in C or Fortran
order and of either byte order read the same.

>>> import os, tempfile
>>> import numpy as np
>>> d = tempfile.mkdtemp()
>>> np.save(os.path.join(d, POINTS), np.array([[0, 0], [1, 0], [0, 1]]))
>>> np.save(os.path.join(d, TRIANGLES), np.array([[0, 1, 2]], dtype=np.int32))
>>> mesh = read(d)
>>> mesh.points.dtype, mesh.triangles.dtype, mesh.triangles.tolist(), mesh.lines.shape
(dtype('float64'), dtype('int64'), [[0, 1, 2]], (0, 2))
"""

from __future__ import annotations

import contextlib
import os
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import BinaryIO

import numpy as np

from delcheck.errors import ReadError
from delcheck.meshdata import MeshData

__all__ = [
    "POINTS",
    "TRIANGLES",
    "LINES",
    "FORMAT",
    "Header",
    "read_header",
    "check_arrays",
    "missing_file",
    "as_ids",
    "is_npy_directory",
    "read",
]

#: The file names of the layout, in the directory.
POINTS, TRIANGLES, LINES = "points.npy", "triangles.npy", "lines.npy"

#: The format name :func:`read` sets in ``MeshData.file_format``.
FORMAT = "npy"


@dataclass(frozen=True)
class Header:
    """A 2-D ``.npy`` array as its header declares it.

    Attributes
    ----------
    name : str
        The file's name (``points.npy``, ...), for messages.
    dtype : numpy.dtype
        Not an object or structured type.
    rows, columns : int
    fortran : bool
        Stored column by column.
    offset : int
        The byte where the data starts.
    """

    name: str
    dtype: np.dtype
    rows: int
    columns: int
    fortran: bool
    offset: int

    @property
    def end(self) -> int:
        """The byte just past the data."""
        return self.offset + self.rows * self.columns * self.dtype.itemsize


def read_header(f: BinaryIO, name: str, size: int) -> Header:
    """Parse the header of a ``.npy`` file and check it against the file's size.

    Parameters
    ----------
    f : binary file
        Positioned at the start of the file; left just past the header.
    name : str
        The file's name, for messages.
    size : int
        The file's size in bytes.

    Returns
    -------
    Header

    Raises
    ------
    ReadError
        Not a ``.npy`` file, not a 2-D array of numbers (objects, records, another
        number of dimensions), or fewer bytes than the header declares.
    """
    try:
        version = np.lib.format.read_magic(f)
        read_array_header = (
            np.lib.format.read_array_header_1_0 if version == (1, 0) else np.lib.format.read_array_header_2_0
        )
        shape, fortran, dtype = read_array_header(f)
    except ValueError as e:
        raise ReadError(f"{name}: not a .npy file ({e})") from None
    if dtype.hasobject or dtype.fields is not None or len(shape) != 2:
        raise ReadError(f"{name}: not a 2-D array of numbers ({shape} {dtype})")
    header = Header(name, dtype, int(shape[0]), int(shape[1]), bool(fortran), f.tell())
    if size < header.end:
        raise ReadError(f"{name}: the header declares more rows than the file holds (truncated file?)")
    return header


def check_arrays(points: Header, triangles: Header, lines: Header | None) -> None:
    """Check the shapes and types of the layout's arrays.

    Raises
    ------
    ReadError
        Points that are not numbers of shape (n, 2) or (n, 3), triangles not
        integers of shape (m, 3), lines not integers of shape (k, 2), no points.
    """
    if points.columns not in (2, 3) or points.dtype.kind not in "fiu":
        raise ReadError(f"{POINTS}: points must be numbers of shape (n, 2) or (n, 3), not {_shape(points)}")
    if triangles.columns != 3 or triangles.dtype.kind not in "iu":
        raise ReadError(f"{TRIANGLES}: triangles must be integers of shape (m, 3), not {_shape(triangles)}")
    if lines is not None and (lines.columns != 2 or lines.dtype.kind not in "iu"):
        raise ReadError(f"{LINES}: lines must be integers of shape (k, 2), not {_shape(lines)}")
    if points.rows == 0:
        raise ReadError(f"{POINTS}: no points")


def _shape(header: Header) -> str:
    return f"({header.rows}, {header.columns}) {header.dtype}"


def missing_file(name: str) -> ReadError:
    """The error for a directory without ``points.npy`` or ``triangles.npy`` (`name`)."""
    return ReadError(f"no {name}: a directory of .npy arrays holds {POINTS} and {TRIANGLES}")


def is_npy_directory(path: str | os.PathLike[str]) -> bool:
    """Whether ``path`` is a directory holding ``points.npy`` (a directory of this layout, maybe incomplete)."""
    p = Path(os.fspath(path))
    return p.is_dir() and (p / POINTS).exists()


def as_ids(values: np.ndarray, name: str) -> np.ndarray:
    """Integer vertex ids as int64, values unchanged.

    Raises
    ------
    ReadError
        An unsigned id that int64 cannot hold.
    """
    if values.dtype.kind == "u" and values.dtype.itemsize == 8 and values.size:
        if int(values.max()) > np.iinfo(np.int64).max:
            raise ReadError(f"{name}: vertex ids beyond int64")
    return values.astype(np.int64, order="C")


def _header(directory: Path, name: str) -> Header:
    with _opened(name):
        with open(directory / name, "rb") as f:
            return read_header(f, name, os.fstat(f.fileno()).st_size)


def _load(directory: Path, name: str) -> np.ndarray:
    with _opened(name):
        try:
            return np.load(directory / name, allow_pickle=False)
        except ValueError as e:  # the header was checked: the file changed since
            raise ReadError(f"{name}: not a .npy file ({e})") from None


@contextlib.contextmanager
def _opened(name: str) -> Iterator[None]:
    """An OS error opening or reading ``name`` as a one-line ReadError."""
    try:
        yield
    except PermissionError:
        raise ReadError(f"{name}: permission denied") from None
    except IsADirectoryError:
        raise ReadError(f"{name}: is a directory") from None
    except OSError as e:
        raise ReadError(f"{name}: cannot read: {e.strerror or e}") from None


def read(path: str | os.PathLike[str]) -> MeshData:
    """Read a directory of ``points.npy``, ``triangles.npy`` and optional ``lines.npy``.

    Parameters
    ----------
    path : str or path-like
        The directory; other files in it are ignored.

    Returns
    -------
    MeshData
        Points as float64 (n, 2) or (n, 3), triangles int64 (m, 3), lines int64
        (k, 2), in stored order; ``file_format`` ``"npy"``.

    Raises
    ------
    ReadError
        A missing ``points.npy`` or ``triangles.npy``, a file that is not a
        ``.npy`` array, an array of the wrong shape or type, a truncated file,
        no points.
    """
    directory = Path(os.fspath(path))
    if not (directory / POINTS).exists():
        raise missing_file(POINTS)
    if not (directory / TRIANGLES).exists():
        raise missing_file(TRIANGLES)
    has_lines = (directory / LINES).exists()
    points_header = _header(directory, POINTS)
    check_arrays(points_header, _header(directory, TRIANGLES), _header(directory, LINES) if has_lines else None)
    points, triangles = _load(directory, POINTS), _load(directory, TRIANGLES)
    lines = _load(directory, LINES) if has_lines else None
    return MeshData(
        path=str(directory),
        points=np.ascontiguousarray(points, dtype=np.float64),  # np.load gave a new array: no copy needed
        triangles=as_ids(triangles, TRIANGLES),
        lines=np.zeros((0, 2), dtype=np.int64) if lines is None else as_ids(lines, LINES),
        file_format=FORMAT,
    )
