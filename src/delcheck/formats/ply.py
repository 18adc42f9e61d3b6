"""Fast PLY reader and writers, equal to meshio's.

Reading follows meshio's reader (``meshio/ply/_ply.py``) rule for rule:

* the header is parsed by a port of meshio's own header loop (``comment`` and
  ``obj_info`` lines skipped, ``element vertex`` then ``element face``);
* binary vertex data becomes one structured :func:`numpy.frombuffer` view,
  with meshio's binary type table (where ``uchar`` is *signed* ``i1``): points
  are the ``x``, ``y``, ``z`` properties wherever they are, every other vertex
  property is point data under its own name, with the file's byte order;
* ASCII vertex data: the first properties named ``x``, ``y`` (and ``z``) are
  the points, the others point data, with meshio's ASCII type table (``uchar``
  is ``uint8``); values go through float64 like ``float()`` then to the
  property's type, as meshio's ``numpy.genfromtxt`` does;
* faces (the ``vertex_indices`` list): 1 item is a ``vertex`` cell, 2 a
  ``line``, 3 a ``triangle``, 4 a ``quad``, more a ``polygon``. Same-size binary
  faces are one strided view; mixed sizes are walked by a small compiled loop
  (meshio walks them in Python).

Declined (meshio decides): other elements or face properties (face colors;
meshio's binary reader misreads them), a list named other than
``vertex_indices``, float vertex indices, empty faces, ASCII vertex data with
comments, blank lines or numbers other than plain decimals, property names
that ``genfromtxt`` would rename, and every header meshio rejects. A header
that declares more vertices or faces than the file can hold, and a truncated
file, are a :class:`~delcheck.errors.ReadError` at once (meshio would try to
allocate the declared size first).

Writing (:func:`write_binary`) produces meshio's binary layout: ``double`` x, y,
z, then the one-dimensional point data as properties, then ``uint8`` counts
and ``int32`` indices. :func:`write_ascii` produces meshio's ASCII bytes, with
the same header: one line per vertex (floats as ``"{}".format`` of a numpy
float, Python's ``repr``; integers in decimal), then ``3 i j k`` lines. Both
write ``comment written by delcheck`` where meshio writes its version and time.

>>> import os, tempfile
>>> import numpy as np
>>> path = os.path.join(tempfile.mkdtemp(), "t.ply")
>>> pts = np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])
>>> write_binary(path, pts, np.array([[0, 1, 2]], dtype=np.int32), {"h": np.arange(3.0)})
>>> m = read(path)
>>> m.points.tolist() == pts.tolist(), m.triangles.tolist(), m.point_data["h"].tolist()
(True, [[0, 1, 2]], [0.0, 1.0, 2.0])
"""

from __future__ import annotations

import io
import os
import re
import sys
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import BinaryIO

import numpy as np

from delcheck.errors import ReadError
from delcheck.formats import (
    _Unsupported,
    check_text_points,
    check_text_triangles,
    count_per_segment,
    parse_floats,
    parse_ints,
    token_positions,
    write_rows,
)
from delcheck.meshdata import MeshData

__all__ = ["read", "write_ascii", "write_binary"]

# meshio's ASCII type table (ply_to_numpy_dtype) ...
_ASCII_TYPES = {
    "char": "i1",
    "uchar": "u1",
    "short": "i2",
    "ushort": "u2",
    "int": "i4",
    "int8": "i1",
    "int32": "i4",
    "int64": "i8",
    "uint": "u4",
    "uint8": "u1",
    "uint16": "u2",
    "uint32": "u4",
    "uint64": "u8",
    "float": "f4",
    "float32": "f4",
    "float64": "f8",
    "double": "f8",
}
# ... and its binary one (ply_to_numpy_dtype_string): no char/short/ushort/int16/float64,
# and "uchar" is signed.
_BINARY_TYPES = {
    "uchar": "i1",
    "uint": "u4",
    "uint8": "u1",
    "uint16": "u2",
    "uint32": "u4",
    "uint64": "u8",
    "int": "i4",
    "int8": "i1",
    "int32": "i4",
    "int64": "i8",
    "float": "f4",
    "float32": "f4",
    "double": "f8",
}
# Type names meshio's writer uses.
_WRITE_TYPES = {
    np.dtype(np.int8): "int8",
    np.dtype(np.int16): "int16",
    np.dtype(np.int32): "int32",
    np.dtype(np.int64): "int64",
    np.dtype(np.uint8): "uint8",
    np.dtype(np.uint16): "uint16",
    np.dtype(np.uint32): "uint32",
    np.dtype(np.uint64): "uint64",
    np.dtype(np.float32): "float",
    np.dtype(np.float64): "double",
}
_CELL_TYPES = {1: "vertex", 2: "line", 3: "triangle", 4: "quad"}

_MAX_HEADER_LINES = 10_000
_MAX_HEADER_LINE = 1 << 20  # bytes
# Names numpy.genfromtxt keeps unchanged (its NameValidator strips punctuation
# and appends "_" to these), so that meshio finds them again.
_PLAIN_NAME = re.compile(r"[A-Za-z0-9_]+\Z")
_GENFROMTXT_EXCLUDED = frozenset({"return", "file", "print"})
_SAFE_WRITE_NAME = re.compile(r"[A-Za-z_][A-Za-z0-9_]*\Z")
# ASCII lists longer than this overflow meshio's uint8 arithmetic on the count.
_MAX_ASCII_LIST = 200


@dataclass
class _Header:
    """What meshio's header loop extracts from a PLY header."""

    encoding: str  # "ascii", "<" or ">"
    n_verts: int = 0
    vertex_props: list[tuple[str, str]] = field(default_factory=list)  # (type, name)
    n_faces: int = 0
    face_props: list[tuple[object, str]] = field(default_factory=list)  # (type or (count, value), name)
    data_start: int = 0


def read(path: str | os.PathLike[str]) -> MeshData:
    """Read a PLY file (ASCII or binary, either byte order) exactly as meshio does.

    Parameters
    ----------
    path : str or path-like

    Returns
    -------
    MeshData
        ``points`` float64 (n, 3) (or (n, 2) for ASCII x, y without z);
        ``triangles`` int64 (m, 3) and ``lines`` int64 (k, 2), the 3- and
        2-item faces in file order; ``ignored_cells`` counts ``vertex``,
        ``quad`` and ``polygon`` faces; ``point_data`` maps every other vertex
        property to its (n,) array in meshio's dtype; no triangle data.

    Raises
    ------
    ReadError
        If the header declares more data than the file holds (truncated).
    _Unsupported
        For every variant left to meshio (see the module notes).
    """
    with open(path, "rb") as f:
        header = _parse_header(f, os.fstat(f.fileno()).st_size)
        if header.encoding == "ascii":
            points, point_data, counts, flat = _read_ascii(f.read(), header)
        else:
            points, point_data, counts, flat = _read_binary(f, os.fstat(f.fileno()).st_size - header.data_start, header)
    triangles, lines, ignored = _split_faces(counts, flat)
    return MeshData(
        path=str(path),
        points=points,
        triangles=triangles,
        lines=lines,
        ignored_cells=ignored,
        point_data=point_data,
        triangle_data={},
        file_format="ply",
    )


# ---------------------------------------------------------------------------
# Header


class _Lines:
    """``readline()`` on the binary file, as meshio calls it."""

    def __init__(self, f: BinaryIO) -> None:
        self.f = f
        self.count = 0

    @property
    def pos(self) -> int:
        return self.f.tell()

    def next_raw(self) -> str:
        self.count += 1
        if self.count > _MAX_HEADER_LINES:
            raise _Unsupported("header too long")
        line = self.f.readline(_MAX_HEADER_LINE)
        if not line:
            raise _Unsupported("end of file in the header")
        if len(line) == _MAX_HEADER_LINE and not line.endswith(b"\n"):
            raise _Unsupported("header line too long")
        try:
            return line.decode().strip()
        except UnicodeDecodeError:
            raise _Unsupported("header line is not UTF-8") from None

    def next(self) -> str:
        """meshio's ``_next_line``: the next line that is not blank or a comment."""
        while True:
            line = self.next_raw()
            if line and line[:7] != "comment":
                return line


def _parse_header(f: BinaryIO, size: int | None = None) -> _Header:
    """A port of meshio's header loop, reading `f` up to the data; declines what meshio rejects or misreads.

    With the file's ``size``: a header declaring more rows than the file can
    hold is a ReadError, before any other check (meshio would loop over them).
    """
    lines = _Lines(f)
    if lines.next_raw() != "ply":
        raise _Unsupported("not a PLY file")
    fmt = lines.next()
    encodings = {
        "format ascii 1.0": "ascii",
        "format binary_big_endian 1.0": ">",
        "format binary_little_endian 1.0": "<",
    }
    if fmt not in encodings:
        raise _Unsupported("unknown format line")
    header = _Header(encodings[fmt])
    seen: list[str] = []
    line = lines.next()
    while line != "end_header":
        m_vert = re.match("element vertex (\\d+)", line)
        m_face = re.match("element face (\\d+)", line)
        if line[:8] == "obj_info":
            line = lines.next()
        elif m_vert is not None:
            seen.append("vertex")
            header.n_verts = int(m_vert.groups()[0])
            line = lines.next()
            while line[:8] == "property":
                m = re.match("property (.+) (.+)", line)
                if m is None:
                    raise _Unsupported("bad property line")
                header.vertex_props.append((m.groups()[0], m.groups()[1]))
                line = lines.next()
        elif m_face is not None:
            seen.append("face")
            header.n_faces = int(m_face.groups()[0])
            line = lines.next()
            while line[:8] == "property":
                if line[:13] == "property list":
                    m = re.match("property list (.+) (.+) (.+)", line)
                    if m is None:
                        raise _Unsupported("bad property line")
                    header.face_props.append((tuple(m.groups()[:-1]), m.groups()[-1]))
                else:
                    m = re.match("property (.+) (.+)", line)
                    if m is None:
                        raise _Unsupported("bad property line")
                    header.face_props.append((m.groups()[0], m.groups()[-1]))
                line = lines.next()
        else:
            raise _Unsupported(f"unexpected header line {line[:40]!r}")
    header.data_start = lines.pos
    try:
        _check_supported(header, seen)
    except _Unsupported:
        # Left to meshio, which would loop over every declared row: refuse a count the file cannot hold.
        if size is not None and _least_bytes(header) - 1 > size - header.data_start:  # - 1: no final newline
            raise ReadError(
                "the header declares more vertices or faces than the file holds (truncated file?)"
            ) from None
        raise
    return header


def _check_supported(header: _Header, seen: list[str]) -> None:
    """Decline (``_Unsupported``) the element and property layouts the numpy readers do not reproduce."""
    if seen not in (["vertex"], ["vertex", "face"]):
        raise _Unsupported("elements other than one vertex then one face element")
    if header.n_verts == 0 or not header.vertex_props:
        raise _Unsupported("no vertices")
    names = [name for _, name in header.vertex_props]
    if len(set(names)) != len(names):
        raise _Unsupported("repeated vertex property names")
    if "face" in seen:
        if (
            len(header.face_props) != 1
            or header.face_props[0][1] != "vertex_indices"
            or not isinstance(header.face_props[0][0], tuple)
        ):
            raise _Unsupported("face properties other than one vertex_indices list")


def _least_bytes(header: _Header) -> int:
    """The fewest bytes the declared rows take: every value in binary (a list at least its count);
    in ASCII a digit and a separator per value."""

    def least(kind: object) -> int:
        if header.encoding == "ascii":
            return 2
        count_or_value = kind[0] if isinstance(kind, tuple) else kind
        return np.dtype(_BINARY_TYPES[count_or_value]).itemsize if count_or_value in _BINARY_TYPES else 1

    vertex = sum(least(kind) for kind, _ in header.vertex_props)
    face = sum(least(kind) for kind, _ in header.face_props)
    return header.n_verts * vertex + header.n_faces * face


def _face_types(header: _Header, table: dict[str, str], order: str) -> tuple[np.dtype, np.dtype] | None:
    """(count dtype, index dtype) of the vertex_indices list, None if there are no faces."""
    if not header.face_props:
        return None
    list_types = header.face_props[0][0]
    if not isinstance(list_types, tuple) or len(list_types) != 2:
        raise _Unsupported("face property that is not a list")
    count_type, index_type = list_types
    if count_type not in table or index_type not in table:
        raise _Unsupported("unknown list types")
    ct, it = np.dtype(order + table[count_type]), np.dtype(order + table[index_type])
    if ct.kind not in "iu" or it.kind not in "iu":
        raise _Unsupported("non-integer list types")
    return ct, it


# ---------------------------------------------------------------------------
# Binary


def _read_binary(
    f: io.BufferedIOBase, available: int, header: _Header
) -> tuple[np.ndarray, dict[str, np.ndarray], np.ndarray, np.ndarray]:
    """Vertices and faces from `f`, positioned at the data, with `available` bytes left.

    The vertex records are read straight into one structured array, which is
    the points array itself when the properties are exactly native
    ``double`` x, y, z (no copy of the coordinates).
    """
    order = header.encoding
    try:
        vdtype = np.dtype([(name, order + _BINARY_TYPES[fmt]) for fmt, name in header.vertex_props])
    except KeyError:
        raise _Unsupported("a vertex property type meshio's binary reader does not know") from None
    names = [name for _, name in header.vertex_props]
    if not {"x", "y", "z"} <= set(names):
        raise _Unsupported("no x, y, z")
    if header.n_verts * vdtype.itemsize > available:
        found = available // vdtype.itemsize
        raise ReadError(f"header declares {header.n_verts} vertices, found {found} (truncated file?)")
    vertices = np.empty(header.n_verts, dtype=vdtype)
    if f.readinto(vertices.view(np.uint8).data) != vertices.nbytes:
        raise ReadError("the file ended while it was read (truncated?)")
    if names == ["x", "y", "z"] and all(vdtype[axis] == np.float64 for axis in names):
        points = vertices.view(np.float64).reshape(-1, 3)
    else:
        points = np.empty((header.n_verts, 3), dtype=np.float64)
        for i, axis in enumerate("xyz"):
            points[:, i] = vertices[axis]
    point_data = {name: vertices[name] for name in names if name not in ("x", "y", "z")}

    types = _face_types(header, _BINARY_TYPES, order)
    if types is None or header.n_faces == 0:
        return points, point_data, np.zeros(0, np.int64), np.zeros(0, np.int64)
    rest = np.empty(available - vertices.nbytes, dtype=np.uint8)
    if f.readinto(rest.data) != len(rest):
        raise ReadError("the file ended while it was read (truncated?)")
    counts, flat = _binary_lists(rest, 0, header.n_faces, *types)
    return points, point_data, counts, flat


def _binary_lists(
    data: bytes | np.ndarray, start: int, n: int, ct: np.dtype, it: np.dtype
) -> tuple[np.ndarray, np.ndarray]:
    """Sizes (n,) int64 and all indices (sum,) int64 of `n` binary lists at `start`.

    Counts are read unsigned, as meshio's ``int.from_bytes`` walk reads them.
    When every list has the same size, the sizes are one broadcast value.
    """
    available = len(data) - start
    cs, isz = ct.itemsize, it.itemsize
    if n * (cs + isz) > available:
        most = available // (cs + isz)
        raise ReadError(f"header declares {n} faces, the file holds at most {most} (truncated file?)")
    uct = np.dtype(f"{ct.byteorder if ct.byteorder in '<>' else '='}u{cs}")
    first = int(np.frombuffer(data, dtype=uct, count=1, offset=start)[0])
    if first >= 1 and n * (cs + first * isz) <= available:
        rows = np.frombuffer(data, dtype=np.dtype([("n", uct), ("v", it, (first,))]), count=n, offset=start)
        if bool(np.all(rows["n"] == first)):
            return np.broadcast_to(np.int64(first), (n,)), _as_int64(rows["v"]).reshape(-1)
    big = uct.byteorder == ">" or (uct.byteorder == "=" and sys.byteorder == "big")
    offsets, counts = _walk(data, start, n, cs, big, isz)
    if np.any(counts == 0):
        raise _Unsupported("empty faces")
    a = np.frombuffer(data, np.uint8)
    flat = np.zeros(int(counts.sum()), dtype=np.int64)
    where = np.cumsum(counts) - counts
    for size in np.unique(counts).tolist():
        rows_k = np.flatnonzero(counts == size)
        byte_pos = (offsets[rows_k] + cs)[:, None] + np.arange(size * isz)
        values = np.ascontiguousarray(a[byte_pos]).view(it).reshape(len(rows_k), size)
        flat[(where[rows_k][:, None] + np.arange(size)).reshape(-1)] = _as_int64(values.reshape(-1))
    return counts, flat


def _as_int64(values: np.ndarray) -> np.ndarray:
    if (
        values.dtype.kind == "u"
        and values.dtype.itemsize == 8
        and len(values)
        and int(values.max()) > np.iinfo(np.int64).max
    ):
        raise _Unsupported("indices beyond int64 (meshio raises)")
    return values.astype(np.int64)


def _walk(data: bytes | np.ndarray, start: int, n: int, cs: int, big: bool, isz: int) -> tuple[np.ndarray, np.ndarray]:
    """Row offsets and counts of `n` variable-length binary lists.

    A sequential walk (each row's length is in the row): a compiled loop from
    :data:`delcheck.engine.COMPILED_PLY_WALK_MIN_FACES` rows, a Python one
    (meshio's) below and on the numpy engine.
    """
    offsets = np.empty(n, dtype=np.int64)
    counts = np.empty(n, dtype=np.int64)
    from .. import engine

    compiled = engine.core() if n >= engine.COMPILED_PLY_WALK_MIN_FACES else None
    walk = compiled.ply_walk if compiled is not None else _python_walk
    done = walk(np.frombuffer(data, np.uint8), start, n, cs, big, isz, offsets, counts)
    if done < n:
        raise ReadError(f"header declares {n} faces, found {done} (truncated file?)")
    return offsets, counts


def _python_walk(buf, at, n, cs, big, isz, offsets, counts):  # type: ignore[no-untyped-def]
    """The compiled walk's contract, in Python; returns the number of complete rows."""
    data = memoryview(buf)
    size = len(data)
    order = "big" if big else "little"
    for i in range(n):
        if at + cs > size:
            return i
        c = int.from_bytes(data[at : at + cs], order)
        end = at + cs + c * isz
        if end > size:
            return i
        offsets[i] = at
        counts[i] = c
        at = end
    return n


# ---------------------------------------------------------------------------
# ASCII


def _read_ascii(body: bytes, header: _Header) -> tuple[np.ndarray, dict[str, np.ndarray], np.ndarray, np.ndarray]:
    """Vertices and faces from `body`, the file after its header."""
    try:
        types = [np.dtype(_ASCII_TYPES[fmt]) for fmt, _ in header.vertex_props]
    except KeyError:
        raise _Unsupported("a vertex property type meshio's ASCII reader does not know") from None
    names = [name for _, name in header.vertex_props]
    if len(names) < 3 or any(not _PLAIN_NAME.match(nm) or nm in _GENFROMTXT_EXCLUDED for nm in names):
        raise _Unsupported("property names numpy.genfromtxt would change")
    if header.n_verts < 2:
        raise _Unsupported("a single vertex (genfromtxt returns a 0-d array)")
    face_types = _face_types(header, _ASCII_TYPES, "=")
    n_faces = header.n_faces if face_types is not None else 0

    n_lines = header.n_verts + n_faces
    found = body.count(b"\n") + (1 if body[-1:] not in (b"", b"\n") else 0)  # a last line may lack "\n"
    if found < header.n_verts:
        raise ReadError(f"header declares {header.n_verts} vertices, found {found} (truncated file?)")
    if found < n_lines:
        raise ReadError(f"header declares {n_faces} faces, found {found - header.n_verts} (truncated file?)")
    a = np.frombuffer(body, np.uint8)
    ends = np.append(np.flatnonzero(a == 10)[:n_lines], len(body))[:n_lines]

    # Vertices: as numpy.genfromtxt(max_rows=n) with meshio's structured dtype.
    stop_v = int(ends[header.n_verts - 1]) + 1
    text = body[:stop_v]
    if b"#" in text:
        raise _Unsupported("comments in the vertex data")
    nprops = len(names)
    starts_v = np.concatenate(([0], ends[: header.n_verts - 1] + 1))
    tok = token_positions(a[:stop_v])
    if np.any(count_per_segment(tok, starts_v) != nprops):
        raise _Unsupported("vertex lines with a different number of values")
    values = parse_floats(text, header.n_verts * nprops).reshape(header.n_verts, nprops)
    int_cols = [i for i, t in enumerate(types) if t.kind in "iu"]
    if int_cols:
        _check_integer_columns(a[:stop_v], tok, nprops, int_cols)
    columns = [_typed_column(values[:, i], t) for i, t in enumerate(types)]
    k = 0
    coords = []
    for axis in ("x", "y", "z"):
        if names[k] == axis:  # meshio: names[0] == "x", names[1] == "y", names[2] == "z"
            coords.append(columns[k])
            k += 1
        else:
            break
    if k < 2:
        raise _Unsupported("the first properties are not x, y")
    points = np.column_stack(coords).astype(np.float64)
    point_data = {names[i]: columns[i] for i in range(k, nprops)}

    if n_faces == 0:
        return points, point_data, np.zeros(0, np.int64), np.zeros(0, np.int64)
    assert face_types is not None
    count_type, index_type = face_types
    stop_f = int(ends[n_lines - 1]) + 1
    ftext = body[stop_v:stop_f]
    starts_f = np.concatenate(([0], ends[header.n_verts : n_lines - 1] + 1 - stop_v))
    per_line = count_per_segment(token_positions(a[stop_v:stop_f]), starts_f)
    if np.any(per_line == 0):
        raise _Unsupported("blank face lines")
    flat = parse_ints(ftext, int(per_line.sum()))
    line_first = np.cumsum(per_line) - per_line
    counts = flat[line_first]
    if np.any(per_line != counts + 1):
        raise _Unsupported("face lines with other than count + 1 numbers")
    if np.any(counts < 1) or np.any(counts > _MAX_ASCII_LIST) or not _fits(counts, count_type):
        raise _Unsupported("face counts meshio does not read")
    keep = np.ones(len(flat), dtype=bool)
    keep[line_first] = False
    indices = flat[keep]
    if not _fits(indices, index_type):
        raise _Unsupported("indices outside their type (meshio raises)")
    return points, point_data, counts, indices


def _typed_column(values: np.ndarray, dtype: np.dtype) -> np.ndarray:
    """float64 values to a property type, as a Python float/int to numpy conversion does."""
    if dtype.kind == "f":
        return values.astype(dtype)
    if np.any(np.abs(values) >= 2.0**53) or not _fits(values, dtype):
        raise _Unsupported("integer property values outside their type")
    return values.astype(dtype)


def _fits(values: np.ndarray, dtype: np.dtype) -> bool:
    if len(values) == 0:
        return True
    info = np.iinfo(dtype)
    return bool(values.min() >= info.min and values.max() <= info.max)


def _check_integer_columns(a: np.ndarray, tok: np.ndarray, nprops: int, int_cols: list[int]) -> None:
    """Decline if an integer property holds a token with '.', 'e' or 'E' (int() fails on it)."""
    marks = np.flatnonzero((a == ord(".")) | (a == ord("e")) | (a == ord("E")))
    if len(marks) == 0:
        return
    token_index = np.searchsorted(tok, marks, side="right") - 1
    if np.isin(token_index % nprops, int_cols).any():
        raise _Unsupported("a non-integer value in an integer property (genfromtxt makes it -1)")


# ---------------------------------------------------------------------------
# Faces to cells


def _split_faces(counts: np.ndarray, flat: np.ndarray) -> tuple[np.ndarray, np.ndarray, dict[str, int]]:
    """Triangles (m, 3), lines (k, 2) and ignored counts from list sizes and indices."""
    ignored: dict[str, int] = {}
    if len(counts) == 0:
        return np.zeros((0, 3), np.int64), np.zeros((0, 2), np.int64), ignored
    if bool(np.all(counts == counts[0])):
        size = int(counts[0])
        blocks = {size: flat.reshape(-1, size)}
    else:
        where = np.cumsum(counts) - counts
        blocks = {}
        for size in np.unique(counts).tolist():
            rows = where[counts == size]
            blocks[size] = flat[rows[:, None] + np.arange(size)]
    for size, cells in blocks.items():
        if size not in (2, 3):
            kind = _CELL_TYPES.get(size, "polygon")
            ignored[kind] = ignored.get(kind, 0) + len(cells)
    triangles = np.ascontiguousarray(blocks.get(3, np.zeros((0, 3), np.int64)), dtype=np.int64)
    lines = np.ascontiguousarray(blocks.get(2, np.zeros((0, 2), np.int64)), dtype=np.int64)
    return triangles, lines, ignored


# ---------------------------------------------------------------------------
# Writing


# Rows per block of the binary writer.
_WRITE_ROWS = 1 << 16


def write_binary(
    path: str | os.PathLike[str],
    points: np.ndarray,
    triangles: np.ndarray,
    point_data: Mapping[str, np.ndarray],
) -> None:
    """Write binary little-endian PLY in meshio's layout: the points as they are, faces in blocks.

    Parameters
    ----------
    path : str or path-like
        Created or truncated.
    points : ndarray of float64, shape (n, 3)
    triangles : ndarray of int32, shape (m, 3)
        Written as ``uint8`` count 3 and three ``int32``; no face element if m = 0.
    point_data : dict of str to ndarray
        Arrays of shape (n,) and a numeric dtype meshio's writer names become
        vertex properties; multi-component arrays are dropped (meshio drops them
        too).

    Raises
    ------
    _Unsupported
        If the data is not that simple (other shapes or dtypes, property names
        that are not identifiers or repeat x, y, z, unknown data types): meshio
        writes it.
    OSError
        If the file cannot be written.
    """
    pts = np.asarray(points)
    tris = np.asarray(triangles)
    if pts.ndim != 2 or pts.shape[1] != 3 or pts.dtype != np.float64:
        raise _Unsupported("points are not float64 (n, 3)")
    if tris.ndim != 2 or tris.shape[1] != 3 or tris.dtype != np.int32:
        raise _Unsupported("triangles are not int32 (m, 3)")
    props = _vertex_properties(point_data, len(pts))
    if any(_WRITE_TYPES[arr.dtype] not in _BINARY_TYPES for _, arr in props):
        # (meshio's binary reader knows no 16-bit signed type: such a file would not read back)
        raise _Unsupported("int16 point data: meshio writes it as a type its binary reader does not know")
    header = _header("binary_little_endian", len(pts), props, len(tris))

    vertex_dtype = np.dtype(
        [(axis, "<f8") for axis in "xyz"] + [(key, arr.dtype.newbyteorder("<")) for key, arr in props]
    )
    face_dtype = np.dtype([("n", "u1"), ("v", "<i4", (3,))])
    with open(path, "wb") as f:
        f.write(header)
        if not props and pts.dtype == vertex_dtype["x"] and pts.flags.c_contiguous:
            f.write(pts.data.cast("B"))  # already the file's layout
        else:
            buffer = np.empty(min(len(pts), _WRITE_ROWS), dtype=vertex_dtype)
            for start in range(0, len(pts), _WRITE_ROWS):
                rows = buffer[: min(_WRITE_ROWS, len(pts) - start)]
                for i, axis in enumerate("xyz"):
                    rows[axis] = pts[start : start + len(rows), i]
                for key, arr in props:
                    rows[key] = arr[start : start + len(rows)]
                f.write(rows.data.cast("B"))
        # In blocks through one small buffer: no file-sized temporaries (their page faults cost more
        # than the copy).
        buffer = np.empty(min(len(tris), _WRITE_ROWS), dtype=face_dtype)
        buffer["n"] = 3
        for start in range(0, len(tris), _WRITE_ROWS):
            rows = buffer[: min(_WRITE_ROWS, len(tris) - start)]
            rows["v"] = tris[start : start + len(rows)]
            f.write(rows.data.cast("B"))


def _vertex_properties(point_data: Mapping[str, np.ndarray], n: int) -> list[tuple[str, np.ndarray]]:
    """The point data meshio's PLY writer writes, as (name, array); declines the unusual."""
    props: list[tuple[str, np.ndarray]] = []
    for key, value in point_data.items():
        arr = np.asarray(value)
        if arr.ndim > 1:
            continue  # meshio: "PLY writer doesn't support multidimensional point data"
        if arr.ndim != 1 or len(arr) != n or arr.dtype not in _WRITE_TYPES:
            raise _Unsupported("point data meshio's writer would reject")
        if not _SAFE_WRITE_NAME.match(key) or key in ("x", "y", "z") or any(key == k for k, _ in props):
            raise _Unsupported("a point data name that is not a plain identifier")
        props.append((key, arr))
    return props


def _header(encoding: str, n: int, props: list[tuple[str, np.ndarray]], m: int) -> bytes:
    """meshio's PLY header (no face element without faces), with delcheck's comment line."""
    lines = ["ply", f"format {encoding} 1.0", "comment written by delcheck", f"element vertex {n:d}"]
    lines += [f"property double {axis}" for axis in "xyz"]
    lines += [f"property {_WRITE_TYPES[arr.dtype]} {key}" for key, arr in props]
    if m:
        lines += [f"element face {m:d}", "property list uint8 int32 vertex_indices"]
    lines.append("end_header")
    return ("\n".join(lines) + "\n").encode("ascii")


def write_ascii(
    path: str | os.PathLike[str],
    points: np.ndarray,
    triangles: np.ndarray,
    point_data: Mapping[str, np.ndarray],
) -> None:
    """Write ASCII PLY exactly as meshio 5.3.5 does, but for the comment line.

    Parameters
    ----------
    path : str or path-like
        Created or truncated.
    points : ndarray of float64, shape (n, 3)
        Finite, n > 0 (meshio's ASCII writer fails without points).
    triangles : ndarray of int32, shape (m, 3)
        Written as ``3 i j k`` lines; with m = 0 there is no face element and
        the vertices are followed by a blank line, as meshio writes them.
    point_data : dict of str to ndarray
        As for :func:`write_binary`; float64 and float32 values must be finite.
        float32 values are written as the float64 ``repr`` of their value, as
        meshio's ``"{}".format`` of a numpy float32 writes them.

    Raises
    ------
    _Unsupported
        As :func:`write_binary`, and for non-finite coordinates or float
        point data, for no points, and for int16 point data (meshio names it
        ``int16``, which its ASCII reader does not know): meshio writes those.
    OSError
        If the file cannot be written.

    >>> import tempfile
    >>> path = os.path.join(tempfile.mkdtemp(), "a.ply")
    >>> pts = np.array([[0.5, 0.0, -0.0], [1e16, 1e-5, 2.0], [1.0, 1.0, 0.0]])
    >>> write_ascii(path, pts, np.array([[0, 1, 2]], dtype=np.int32), {"k": np.arange(3, dtype=np.int8)})
    >>> print(open(path).read(), end="")
    ply
    format ascii 1.0
    comment written by delcheck
    element vertex 3
    property double x
    property double y
    property double z
    property int8 k
    element face 1
    property list uint8 int32 vertex_indices
    end_header
    0.5 0.0 -0.0 0
    1e+16 1e-05 2.0 1
    1.0 1.0 0.0 2
    3 0 1 2
    """
    pts = check_text_points(points)
    tris = check_text_triangles(triangles, (np.int32,))
    props = _vertex_properties(point_data, len(pts))
    if any(_WRITE_TYPES[arr.dtype] not in _ASCII_TYPES for _, arr in props):
        raise _Unsupported("int16 point data: meshio writes it as a type its ASCII reader does not know")
    columns = [pts] if not props else [pts[:, 0], pts[:, 1], pts[:, 2]]
    row = "%r %r %r"
    for _, arr in props:
        if arr.dtype.kind == "f":
            if not np.isfinite(arr).all():
                raise _Unsupported("non-finite point data")
            columns.append(arr.astype(np.float64))
            row += " %r"
        else:
            columns.append(arr)
            row += " %d"
    with open(path, "wb") as f:
        f.write(_header("ascii", len(pts), props, len(tris)))
        write_rows(f, row + "\n", columns)
        if not len(tris):
            f.write(b"\n")  # meshio's "\n".join([]) + "\n" for the empty triangle block
        write_rows(f, "3 %d %d %d\n", [tris])
