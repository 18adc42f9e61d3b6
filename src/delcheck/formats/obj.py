"""Fast Wavefront OBJ reader and writer, equal to meshio's.

meshio's reader (``meshio/obj/_obj.py``) reads the file line by line in text
mode and keeps:

* ``v`` lines as points (every line must have the same number of values),
* ``vn`` and ``vt`` lines as point data ``"obj:vn"`` and ``"obj:vt"``,
* ``f`` lines as faces, the first ``/``-separated number of each item, minus
  one: triangles, quads, and every other size as polygons,
* ``g`` lines as group boundaries: each face gets the cell data
  ``"obj:group_ids"``, the number of ``g`` lines before it minus one,

and ignores everything else (comments, ``o``, ``s``, ``usemtl``, ``mtllib``,
``l``, ...). :func:`read` does the same on the whole buffer at once: it finds
the lines of each kind with numpy, copies each kind's lines out in runs and
parses them with numpy's text parser, which calls the same
``PyOS_string_to_double`` as ``float()``.

meshio drops ``l`` lines (polylines); delcheck reads them as constraint
segments on both paths, through :func:`polyline_segments`: ``l v1 v2 ... vk``
gives the k - 1 segments ``(v1, v2), ..., (vk-1, vk)`` in ``MeshData.lines``.
Items may be ``v`` or ``v/vt`` (the ``vt`` is not used); a negative index is
relative, as the OBJ format defines it (``-1`` is the latest ``v`` line
before the ``l`` line). For files the fast reader declines,
:func:`delcheck.io.read_mesh` adds :func:`read_polylines` to meshio's result.
A malformed ``l`` line (fewer than two items, an item that is not an integer
with an optional ``/vt``, index 0) is a ReadError on either path.

Notes
-----
Negative OBJ indices are *relative* (``-1`` is the latest vertex), but meshio
subtracts one from every index, so ``f -3 -2 -1`` gives the triangle
``[-4, -3, -2]``. This reader reproduces that, as it must to agree with the
meshio path; the indices then fail validation as out of range.

Declined (meshio decides): non-ASCII bytes in ``v``/``vn``/``vt``/``f`` lines
or in a keyword, or a file the locale encoding cannot decode, numbers
written with anything but digits, signs, ``.`` and ``e`` (``nan``, ``inf``,
``1_000``), non-ASCII bytes or any of the malformations above in ``l``
lines (so that meshio's own errors come first), ``f`` items that do not start with an integer or whose tail after
``/`` is not made of integers, ``v`` lines with other than 2 or 3 values or
with varying counts, ``vn``/``vt`` counts that differ from the vertex count or
vary, a file without vertices.

>>> import os, tempfile
>>> path = os.path.join(tempfile.mkdtemp(), "q.obj")
>>> with open(path, "w") as f:
...     _ = f.write("# square\\r\\nv 0 0\\r\\nv 1 0\\r\\nv 1 1\\r\\nv 0 1\\r\\ng a\\r\\nf 1//1 2//1 3//1\\r\\nf -4 -2 -1\\r\\n")
>>> m = read(path)
>>> m.points.shape, m.triangles.tolist(), m.triangle_data["obj:group_ids"].tolist()
((4, 2), [[0, 1, 2], [-5, -3, -2]], [0, 0])
>>> with open(path, "a") as f:
...     _ = f.write("l 1 2/1 3\\nl -1 -4\\n")
>>> read(path).lines.tolist()
[[0, 1], [1, 2], [3, 0]]

Writing (:func:`write`) produces meshio's writer's bytes (``meshio/obj/_obj.py``)
but for the first comment line: ``v x y z`` lines with each float as
``"{}".format`` of a numpy float64 (Python's ``repr``), then ``f i j k`` lines
with 1-based indices.

>>> write(path, np.array([[0.5, 0.0, -0.0], [1e16, 1e-5, 2.0]]), np.array([[0, 1, 1]]), {})
>>> print(open(path).read(), end="")
# written by delcheck
v 0.5 0.0 -0.0
v 1e+16 1e-05 2.0
f 1 2 2
"""

from __future__ import annotations

import locale
import os
import re
from collections.abc import Mapping

import numpy as np

from delcheck.errors import ReadError
from delcheck.formats import (
    _Unsupported,
    check_text_points,
    check_text_triangles,
    gather_lines,
    parse_floats,
    parse_ints,
    split_lines,
    token_positions,
    tokens_per_segment,
    write_rows,
)
from delcheck.meshdata import MeshData

__all__ = ["read", "write", "polyline_segments", "read_polylines"]

# Whitespace for str.split() that is not a line break for readline(): spaces.
_TO_SPACE = bytes.maketrans(b"\t\x0b\x0c\x1c\x1d\x1e\x1f", b"       ")
_SPACE, _NL, _HASH = 32, 10, ord("#")
_V, _N, _T, _F, _G, _L = (ord(c) for c in "vntfgl")

# An l item: a vertex index, optionally with a texture index after a slash.
_L_ITEM = re.compile(r"([+-]?[0-9]+)(?:/[+-]?[0-9]+)?")


def read(path: str | os.PathLike[str]) -> MeshData:
    """Read an OBJ file exactly as meshio does.

    Parameters
    ----------
    path : str or path-like

    Returns
    -------
    MeshData
        ``points`` float64 (n, 2) or (n, 3); ``triangles`` int64 (m, 3), the
        3-item faces in file order, each index minus one; ``lines`` int64
        (k, 2), the segments of the ``l`` lines (see :func:`polyline_segments`);
        ``ignored_cells`` counts ``quad`` (4 items) and ``polygon`` (any other
        number); ``point_data`` ``"obj:vt"``/``"obj:vn"`` float64 (n, k) when
        present; ``triangle_data["obj:group_ids"]`` int64 (m,) when m > 0.

    Raises
    ------
    _Unsupported
        For every variant left to meshio (see the module notes).
    """
    buf, a, starts, ends = _normalized(path)
    per_line = tokens_per_segment(a, starts)  # keyword included
    last = len(a) - 1
    c0 = a[starts]
    c1 = a[np.minimum(starts + 1, last)]
    c2 = a[np.minimum(starts + 2, last)]
    end1 = (c1 == _SPACE) | (c1 == _NL)
    end2 = (c2 == _SPACE) | (c2 == _NL)
    is_v = (c0 == _V) & end1
    is_vn = (c0 == _V) & (c1 == _N) & end2
    is_vt = (c0 == _V) & (c1 == _T) & end2
    is_f = (c0 == _F) & end1
    is_g = (c0 == _G) & end1
    is_l = (c0 == _L) & end1

    if not buf.isascii():
        _check_non_ascii(buf, a, starts, ends, is_v | is_vn | is_vt | is_f | is_l, is_g | (c0 == _HASH))

    rows_v = np.flatnonzero(is_v)
    rows_vn = np.flatnonzero(is_vn)
    rows_vt = np.flatnonzero(is_vt)
    rows_f = np.flatnonzero(is_f)
    rows_l = np.flatnonzero(is_l)
    if len(rows_v) == 0:
        raise _Unsupported("no vertices")
    if len(rows_l):  # read before the keywords are blanked; few lines, so a Python loop
        v_before = np.cumsum(is_v, dtype=np.int64)[rows_l]
        records = [
            (bytes(buf[s:e]).decode("ascii").split()[1:], int(n))
            for s, e, n in zip(starts[rows_l].tolist(), ends[rows_l].tolist(), v_before.tolist())
        ]
        try:
            lines = polyline_segments(records)
        except ReadError as exc:
            raise _Unsupported(str(exc)) from None
    else:
        lines = np.zeros((0, 2), dtype=np.int64)

    # Blank the keywords so that each kind's lines hold nothing but numbers.
    a[starts[rows_v]] = _SPACE
    a[starts[rows_f]] = _SPACE
    for rows in (rows_vn, rows_vt):
        a[starts[rows]] = _SPACE
        a[starts[rows] + 1] = _SPACE

    points = _value_block(buf, starts, ends, rows_v, per_line[rows_v] - 1, "v")
    if points.shape[1] not in (2, 3):
        raise _Unsupported(f"vertices with {points.shape[1]} values")
    point_data: dict[str, np.ndarray] = {}
    for key, rows in (("obj:vt", rows_vt), ("obj:vn", rows_vn)):
        if len(rows):
            values = _value_block(buf, starts, ends, rows, per_line[rows] - 1, key)
            if len(values) != len(points) or values.shape[1] == 0:
                raise _Unsupported(f"{key} has {len(values)} rows for {len(points)} vertices")
            point_data[key] = values

    sizes, indices = _faces(buf, starts, ends, rows_f, per_line[rows_f] - 1)
    if not is_g.any():  # no group line: every face is in group -1
        group_ids = np.full(len(rows_f), -1, dtype=np.int64)
    else:
        group_ids = (np.cumsum(is_g, dtype=np.int64)[rows_f] - 1) if len(rows_f) else np.zeros(0, np.int64)

    is_tri = sizes == 3
    all_triangles = len(sizes) and bool(is_tri.all())
    if all_triangles:
        triangles = indices.reshape(-1, 3)
    else:
        offsets = np.cumsum(sizes) - sizes
        triangles = indices[offsets[is_tri][:, None] + np.arange(3)]
    np.subtract(triangles, 1, out=triangles)  # a fresh array either way
    ignored: dict[str, int] = {}
    n_quad = int(np.count_nonzero(sizes == 4))
    n_poly = len(sizes) - int(np.count_nonzero(is_tri)) - n_quad
    if n_quad:
        ignored["quad"] = n_quad
    if n_poly:
        ignored["polygon"] = n_poly
    triangle_data = {"obj:group_ids": group_ids if all_triangles else group_ids[is_tri]} if len(triangles) else {}

    return MeshData(
        path=str(path),
        points=np.ascontiguousarray(points, dtype=np.float64),
        triangles=np.ascontiguousarray(triangles, dtype=np.int64),
        lines=lines,
        ignored_cells=ignored,
        point_data=point_data,
        triangle_data=triangle_data,
        file_format="obj",
    )


def polyline_segments(records: list[tuple[list[str], int]]) -> np.ndarray:
    """The constraint segments of OBJ ``l`` lines.

    Parameters
    ----------
    records : list of (list of str, int)
        Per ``l`` line, in file order: its items (the keyword left out) and the
        number of ``v`` lines before it.

    Returns
    -------
    ndarray of int64, shape (k, 2)
        Each line of j items gives j - 1 segments between consecutive items,
        0-based: a positive index minus one, a negative one relative (``-1``
        is the latest vertex before the line). Indices are not checked
        against the vertex count.

    Raises
    ------
    ReadError
        For a line with fewer than two items, an item that is not an integer
        optionally followed by ``/`` and an integer, or the index 0.

    Examples
    --------
    >>> polyline_segments([(["1", "2/5", "3"], 3), (["-1", "-3"], 4)]).tolist()
    [[0, 1], [1, 2], [3, 1]]
    """
    segments: list[tuple[int, int]] = []
    for items, v_before in records:
        if len(items) < 2:
            raise ReadError("an l line with fewer than 2 vertices")
        indices = []
        for item in items:
            match = _L_ITEM.fullmatch(item)
            if match is None:
                raise ReadError(f"an l item that is not a vertex index: {item[:20]!r}")
            index = int(match.group(1))
            if index == 0:
                raise ReadError("an l item with index 0 (OBJ indices start at 1)")
            indices.append(index - 1 if index > 0 else v_before + index)
        segments.extend(zip(indices[:-1], indices[1:]))
    return np.array(segments, dtype=np.int64).reshape(-1, 2)


def read_polylines(path: str | os.PathLike[str]) -> np.ndarray:
    """The ``l`` segments of an OBJ file, read line by line as meshio reads it.

    For files the fast reader leaves to meshio, which drops ``l`` lines.

    Parameters
    ----------
    path : str or path-like
        A file meshio has read (so the locale encoding decodes it).

    Returns
    -------
    ndarray of int64, shape (k, 2)
        As :func:`polyline_segments` gives them.

    Raises
    ------
    ReadError
        For a malformed ``l`` line (see :func:`polyline_segments`).
    """
    records: list[tuple[list[str], int]] = []
    n_vertices = 0
    with open(path, encoding=locale.getpreferredencoding(False)) as f:
        for line in f:
            split = line.split()  # meshio: line.strip().split(), keyword split[0]
            if not split:
                continue
            if split[0] == "v":
                n_vertices += 1
            elif split[0] == "l":
                records.append((split[1:], n_vertices))
    return polyline_segments(records)


def _normalized(path: str | os.PathLike[str]) -> tuple[bytearray, np.ndarray, np.ndarray, np.ndarray]:
    """The file as meshio's text-mode readline sees it, in a writable buffer.

    Universal newlines become ``\\n``; the other ASCII characters ``str.split``
    treats as whitespace become spaces; leading spaces are removed (meshio
    strips every line); the buffer ends with a newline.

    Returns
    -------
    buf : bytearray
    a : ndarray of uint8, shape (len(buf),)
        A writable view of `buf`.
    starts, ends : ndarray of intp, shape (L,)
        The lines, as :func:`~delcheck.formats.split_lines` gives them.
    """
    size = os.path.getsize(path)
    data = bytearray(size + 1)  # room for a final newline
    with open(path, "rb") as f:
        got = f.readinto(data)
    del data[got:]
    if b"\r" in data:
        data = data.replace(b"\r\n", b"\n").replace(b"\r", b"\n")
    if not data.endswith(b"\n"):
        data += b"\n"
    a = np.frombuffer(data, dtype=np.uint8)
    starts, ends = split_lines(a)
    if np.count_nonzero(a < 32) != len(ends):  # tabs and the like: spaces (same offsets)
        data = data.translate(_TO_SPACE)
        a = np.frombuffer(data, dtype=np.uint8)
    if data[:1] == b" " or b"\n " in data:
        data = bytearray(re.sub(rb"\n +", b"\n", data).lstrip(b" "))
        a = np.frombuffer(data, dtype=np.uint8)
        starts, ends = split_lines(a)
    return data, a, starts, ends


def _check_non_ascii(
    buf: bytearray, a: np.ndarray, starts: np.ndarray, ends: np.ndarray, data_line: np.ndarray, safe_line: np.ndarray
) -> None:
    """Accept non-ASCII text only where meshio ignores it, in a file it can decode.

    Comment and ``g`` lines may hold any text. Another line may if its keyword
    ends with an ASCII space before the first non-ASCII character (``usemtl
    Matériau``): a non-ASCII space could otherwise make it a ``v`` or ``f``
    line for ``str.split``. Lines with vertex or face data must be ASCII.
    """
    try:
        bytes(buf).decode(locale.getpreferredencoding(False))
    except (UnicodeDecodeError, LookupError):
        raise _Unsupported("not decodable in the locale encoding") from None
    where = np.flatnonzero(a >= 128)
    rows, first = np.unique(np.searchsorted(ends, where), return_index=True)
    if np.any(data_line[rows]):
        raise _Unsupported("non-ASCII characters in vertex or face lines")
    other = ~safe_line[rows]
    if np.count_nonzero(other) > 10_000:
        raise _Unsupported("many lines with non-ASCII characters")
    for row, pos in zip(rows[other].tolist(), where[first][other].tolist()):
        if buf.find(b" ", int(starts[row]), pos) < 0:
            raise _Unsupported("a non-ASCII character in a line's keyword")


def _value_block(
    buf: bytearray, starts: np.ndarray, ends: np.ndarray, rows: np.ndarray, counts: np.ndarray, what: str
) -> np.ndarray:
    """The numbers of the given (keyword-blanked) lines, `counts` per line, as float64 (r, k); k must not vary."""
    width = int(counts[0])
    if np.any(counts != width):
        raise _Unsupported(f"{what} lines with different numbers of values")
    text, _ = gather_lines(buf, starts, ends, rows)
    return parse_floats(text, width * len(rows)).reshape(len(rows), width)


def _faces(
    buf: bytearray, starts: np.ndarray, ends: np.ndarray, rows: np.ndarray, sizes: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """The first number of every item of the given (keyword-blanked) ``f`` lines, int64 (sizes.sum(),)."""
    if len(rows) == 0:
        return sizes, np.zeros(0, np.int64)
    if np.any(sizes == 0):
        raise _Unsupported("an f line without items")
    text, _ = gather_lines(buf, starts, ends, rows)
    total = int(sizes.sum())
    if b"/" not in text:
        return sizes, parse_ints(text, total)
    # "a/b/c", "a//c", "a/b": parse every /-separated number, keep each item's first.
    items = token_positions(np.frombuffer(text, np.uint8))
    unslashed = text.replace(b"/", b" ")
    numbers = token_positions(np.frombuffer(unslashed, np.uint8))
    values = parse_ints(unslashed, len(numbers))
    first = np.searchsorted(numbers, items)
    if (
        len(items) != total
        or np.any(first >= len(numbers))
        or np.any(numbers[np.minimum(first, len(numbers) - 1)] != items)
    ):
        raise _Unsupported("an f item that starts with '/'")
    return sizes, values[first]


# ---------------------------------------------------------------------------
# Writing


def write(
    path: str | os.PathLike[str],
    points: np.ndarray,
    triangles: np.ndarray,
    point_data: Mapping[str, np.ndarray],
) -> None:
    """Write OBJ exactly as meshio 5.3.5 does, but for the first comment line.

    Parameters
    ----------
    path : str or path-like
        Created or truncated.
    points : ndarray of float64, shape (n, 3)
        Finite, n > 0; written as ``v x y z`` lines, each coordinate as
        Python's ``repr`` (meshio's ``f"{p[0]}"`` of a numpy float64 is that).
    triangles : ndarray of int32 or int64, shape (m, 3)
        Written as ``f i j k`` lines with 1-based indices (m = 0: none).
    point_data : dict of str to ndarray
        Not written (meshio writes none but ``obj:vn`` and ``obj:vt``).

    Raises
    ------
    _Unsupported
        For other points or triangles (shapes, dtypes, non-finite coordinates,
        no points, an index that overflows when made 1-based), and for
        ``obj:vn`` or ``obj:vt`` point data: meshio writes them.
    OSError
        If the file cannot be written.
    """
    if "obj:vn" in point_data or "obj:vt" in point_data:
        raise _Unsupported("normals or texture coordinates: meshio writes them")
    pts = check_text_points(points)
    tris = check_text_triangles(triangles)
    if tris.size and int(tris.max()) >= np.iinfo(tris.dtype).max:
        raise _Unsupported("an index that overflows when made 1-based")
    with open(path, "wb") as f:
        f.write(b"# written by delcheck\n")
        write_rows(f, "v %r %r %r\n", [pts])
        write_rows(f, "f %d %d %d\n", [tris], offset=1)
