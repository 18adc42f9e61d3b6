"""Triangle's own files: ``.node``, ``.ele`` and ``.poly`` (Shewchuk's formats), read and written.

meshio has no reader for them (it reads ``.node``/``.ele`` as TetGen's 3D
format), so this module follows Triangle's own description of the formats
(``triangle -h``, and the ``triangle.node.html``, ``triangle.ele.html`` and
``triangle.poly.html`` pages of Triangle's site):

* ``.node``: a header ``<vertices> <dimension (2)> <attributes> <boundary
  markers (0 or 1)>``, then one line per vertex: ``<number> <x> <y>
  [attributes] [marker]``.
* ``.ele``: a header ``<triangles> <nodes per triangle> <attributes>``, then
  ``<number> <corner> <corner> <corner> [attributes]``, corners counter-clockwise,
  as vertex numbers of the ``.node``.
* ``.poly``: a vertex section like a ``.node`` (its count may be 0: the
  vertices are then those of the ``.node``, as in every ``.poly`` Triangle
  writes), ``<segments> <markers (0 or 1)>`` and ``<number> <endpoint>
  <endpoint> [marker]`` lines, ``<holes>`` and ``<number> <x> <y>`` lines, and
  an optional regions section (not read).

Everything after a ``#`` on a line is a comment, blank lines are skipped,
whitespace does not matter within a line. Vertices, triangles, segments and
holes are numbered consecutively from 0 or 1; the first vertex number of the
``.node`` says which, for the vertex numbers in the ``.ele`` and the ``.poly``
(as Triangle decides it). Missing trailing header fields take Triangle's
defaults (dimension 2, no attributes, no markers, 3 nodes per triangle).
Whatever follows the declared records of a ``.node`` or ``.ele`` is ignored,
as Triangle ignores it (a ``.poly`` copied to ``.node`` reads as its vertices).

Stricter than Triangle, which fills missing fields with zeros and never looks
at record numbers: every record line must have exactly the fields its header
declares, the numbers must be consecutive, and integer fields must hold
integers; a file that breaks a rule is a :class:`~delcheck.errors.ReadError`
naming the file and the line. Quadratic (6-node, ``triangle -o2``) elements
are refused: their corners alone would leave the midside nodes as unused
points of the mesh, and the verdict would be about a different point set.

Attributes and markers become ``point_data`` (``triangle:marker``,
``triangle:attribute_0``, ...), ``triangle_data`` (``triangle:attribute_0``,
...) and ``line_data`` (``triangle:marker``); holes and regions are read (and
checked) but not kept.

>>> import os, tempfile
>>> d = tempfile.mkdtemp()
>>> with open(os.path.join(d, "sq.node"), "w") as f:
...     _ = f.write("# a square\\n4 2 0 1\\n1 0 0 1\\n2 1 0 1\\n3 1 1 1\\n4 0 1 1\\n")
>>> with open(os.path.join(d, "sq.ele"), "w") as f:
...     _ = f.write("2 3 0\\n1 1 2 3\\n2 1 3 4  # the last one\\n")
>>> mesh = read(os.path.join(d, "sq.ele"))
>>> mesh.triangles.tolist(), mesh.point_data["triangle:marker"].tolist()
([[0, 1, 2], [0, 2, 3]], [1, 1, 1, 1])
"""

from __future__ import annotations

import os
import re
from collections.abc import Mapping
from pathlib import Path

import numpy as np

from delcheck.errors import ReadError, WriteError
from delcheck.formats import _Unsupported, gather_lines, parse_floats, split_lines, tokens_per_segment, write_rows
from delcheck.meshdata import MeshData

__all__ = ["read", "write", "companion", "MARKER", "ATTRIBUTE"]

#: The name of a marker column in point_data and line_data.
MARKER = "triangle:marker"
#: The prefix of the attribute columns in point_data and triangle_data (``triangle:attribute_0``, ...).
ATTRIBUTE = "triangle:attribute_"

_INTEGER = re.compile(rb"[+-]?[0-9]+\Z")
_HASH, _SPACE = ord("#"), 32
# Control bytes that are neither a tab nor a line break make the file not a text file.
_CONTROL = np.zeros(256, dtype=bool)
_CONTROL[:32] = True
_CONTROL[[9, 10, 13]] = False
# Integers beyond this are not exact as float64 (every field is parsed as one).
_EXACT_INT = 2**53


def companion(ele_path: str | os.PathLike[str], extension: str) -> Path:
    """The file beside an ``.ele`` with the same name and another extension.

    >>> companion("out/A.1.ele", ".node").as_posix()
    'out/A.1.node'
    """
    p = Path(os.fspath(ele_path))
    stem = p.name[:-4] if p.name.lower().endswith(".ele") else p.name
    return p.with_name(stem + extension)


class _File:
    """One Triangle file: comments blanked, lines with their token counts, a cursor over the
    lines that hold anything."""

    def __init__(self, path: Path, named: bool):
        self.path = path
        self.name = "" if named else path.name
        try:
            raw = path.read_bytes()
        except FileNotFoundError:
            raise ReadError(f"no {path.name} beside it (Triangle's vertices are in the .node)") from None
        except IsADirectoryError:
            raise ReadError(f"{path.name} is a directory") from None
        except PermissionError:
            raise ReadError(f"{path.name}: permission denied") from None
        except OSError as exc:
            raise ReadError(f"cannot open {path.name}: {exc.strerror or exc}") from None
        buf = bytearray(raw if raw.endswith(b"\n") else raw + b"\n")
        a = np.frombuffer(buf, dtype=np.uint8)
        self.starts, self.ends = split_lines(a)
        hashes = np.flatnonzero(a == _HASH)
        if len(hashes):  # blank every comment, from its '#' to the end of its line
            line_of = np.searchsorted(self.ends, hashes)
            first = np.concatenate(([True], line_of[1:] != line_of[:-1]))
            mark = np.zeros(len(a) + 1, dtype=np.int8)
            mark[hashes[first]] = 1
            mark[self.ends[line_of[first]]] = -1
            a[np.cumsum(mark, dtype=np.int8)[:-1].astype(bool)] = _SPACE
        control = np.flatnonzero(_CONTROL[a])
        if len(control):
            raise self.error(int(np.searchsorted(self.ends, control[0])), "not a text file (a control character)")
        self.buf, self.a = buf, a
        self.counts = tokens_per_segment(a, self.starts)
        self.rows = np.flatnonzero(self.counts > 0)
        self.cursor = 0

    def error(self, line: int | None, message: str) -> ReadError:
        head = " ".join(filter(None, [self.name, f"line {line + 1}" if line is not None else ""]))
        return ReadError(f"{head}: {message}" if head else message)

    def line(self, row: int) -> bytes:
        return bytes(self.buf[self.starts[row] : self.ends[row]])

    def header(self, what: str, fields: list[str], defaults: list[int]) -> tuple[list[int], int]:
        """The next line as the header of a section: at most ``len(fields)`` integers, the
        missing trailing ones taken from ``defaults`` (the first field is required)."""
        if self.cursor >= len(self.rows):
            raise self.error(None, f"no {what} line (empty or truncated file)")
        row = int(self.rows[self.cursor])
        self.cursor += 1
        tokens = self.line(row).split()
        if len(tokens) > len(fields):
            raise self.error(
                row, f"{len(tokens)} numbers where the {what} line has at most {len(fields)} ({', '.join(fields)})"
            )
        values = []
        for token in tokens:
            if not _INTEGER.match(token):
                raise self.error(row, f"{_show(token)} in the {what} line is not an integer")
            values.append(int(token))
        values += defaults[len(values) :]
        for name, value in zip(fields, values):
            if value < 0:
                raise self.error(row, f"{name} must not be negative, not {value}")
            if value >= _EXACT_INT:
                raise self.error(row, f"{value} {name}: too many")
        return values, row

    def records(self, count: int, width: int, what: str, layout: str) -> tuple[np.ndarray, np.ndarray]:
        """The next ``count`` lines, each exactly ``width`` numbers: (values (count, width), line rows)."""
        rows = self.rows[self.cursor : self.cursor + count]
        if len(rows) < count:
            raise self.error(None, f"{count} {what} declared, {len(rows)} found (truncated file?)")
        bad = np.flatnonzero(self.counts[rows] != width)
        if len(bad):
            row = int(rows[bad[0]])
            raise self.error(row, f"{int(self.counts[row])} fields, expected {width} ({layout})")
        self.cursor += count
        if count == 0:
            return np.zeros((0, width)), rows
        text, _ = gather_lines(self.buf, self.starts, self.ends, rows)
        try:
            values = parse_floats(text, count * width)
        except _Unsupported:  # nan, inf, or not a number: parsed one by one, to name the line
            values = self._slow(rows, width)
        return values.reshape(count, width), rows

    def _slow(self, rows: np.ndarray, width: int) -> np.ndarray:
        values = np.empty((len(rows), width))
        for i, row in enumerate(rows.tolist()):
            tokens = self.line(row).split()
            if len(tokens) != width:
                raise self.error(row, f"{len(tokens)} fields, expected {width}")
            for j, token in enumerate(tokens):
                try:
                    if b"_" in token:
                        raise ValueError
                    values[i, j] = float(token)
                except ValueError:
                    raise self.error(row, f"{_show(token)} is not a number") from None
        return values

    def integers(self, column: np.ndarray, rows: np.ndarray, what: str) -> np.ndarray:
        """A column of integer fields as int64; an error naming the first line that holds none."""
        with np.errstate(invalid="ignore"):
            ok = np.isfinite(column) & (np.floor(column) == column) & (np.abs(column) < _EXACT_INT)
        if not ok.all():
            i = int(np.flatnonzero(~ok)[0])
            raise self.error(int(rows[i]), f"{what} {float(column[i])!r} is not an integer")
        return column.astype(np.int64)

    def numbering(self, ids: np.ndarray, rows: np.ndarray, what: str) -> int:
        """Check that records are numbered consecutively from 0 or 1; returns the first number."""
        if len(ids) == 0:
            return 1
        first = int(ids[0])
        if first not in (0, 1):
            raise self.error(int(rows[0]), f"{what} numbers must start at 0 or 1, not at {first}")
        bad = np.flatnonzero(ids != first + np.arange(len(ids)))
        if len(bad):
            i = int(bad[0])
            raise self.error(
                int(rows[i]), f"{what} number {int(ids[i])} where {first + i} was expected (numbered consecutively)"
            )
        return first

    def vertices(self) -> tuple[np.ndarray, int, dict[str, np.ndarray], int]:
        """A vertex section (.node, or the first of a .poly): (points (n, 2), first number, point data, n)."""
        (n, dim, n_attr, n_markers), row = self.header(
            "vertex count", ["vertices", "dimension", "attributes", "boundary markers"], [0, 2, 0, 0]
        )
        if dim != 2:
            raise self.error(row, f"dimension {dim}: Triangle's files hold 2D vertices only")
        if n_markers not in (0, 1):
            raise self.error(row, f"{n_markers} boundary markers per vertex, expected 0 or 1")
        width = 3 + n_attr + n_markers
        layout = (
            "vertex number, x, y" + (f", {n_attr} attributes" if n_attr else "") + (", marker" if n_markers else "")
        )
        values, rows = self.records(n, width, "vertices", layout)
        first = self.numbering(self.integers(values[:, 0], rows, "vertex number"), rows, "vertex")
        data = {f"{ATTRIBUTE}{i}": np.ascontiguousarray(values[:, 3 + i]) for i in range(n_attr if n else 0)}
        if n_markers:
            data[MARKER] = self.integers(values[:, -1], rows, "boundary marker")
        return np.ascontiguousarray(values[:, 1:3]), first, data, n


def _show(token: bytes) -> str:
    return repr(token.decode("utf-8", "replace")[:40])


def read(path: str | os.PathLike[str]) -> MeshData:
    """Read an ``.ele`` file with the ``.node`` beside it and the ``.poly`` when there is one.

    Parameters
    ----------
    path : str or path-like
        The ``.ele`` file (``A.1.ele``); ``A.1.node`` must exist beside it,
        ``A.1.poly`` may.

    Returns
    -------
    MeshData
        ``points`` float64 (n, 2) in the ``.node``'s order; ``triangles``
        int64 (m, 3), the corners, 0-based; ``lines`` int64 (k, 2), the
        ``.poly``'s segments, 0-based (none without a ``.poly``);
        ``point_data``: ``triangle:attribute_i`` float64 and ``triangle:marker``
        int64 when the ``.node`` has them; ``triangle_data``:
        ``triangle:attribute_i`` float64; ``line_data``: ``triangle:marker``;
        ``file_format`` ``"triangle"``. Vertex numbers are kept as stored
        (minus the first number), not checked against n: validation does that.

    Raises
    ------
    ReadError
        One line naming the file (when it is not the ``.ele``) and the line:
        a missing ``.node``, a header or record that breaks the format, a
        ``.poly`` whose own vertices are not the ``.node``'s, 6-node elements.
    """
    ele_path = Path(os.fspath(path))
    ele = _File(ele_path, named=True)
    node = _File(companion(ele_path, ".node"), named=False)
    points, first, point_data, n = node.vertices()
    if n == 0:
        raise node.error(None, "no vertices")

    (m, corners, n_attr), row = ele.header(
        "triangle count", ["triangles", "nodes per triangle", "attributes"], [0, 3, 0]
    )
    if corners == 6:
        raise ele.error(
            row,
            "6 nodes per triangle (quadratic elements, triangle -o2): only 3-node triangles "
            "are read (the midside nodes would be unused points)",
        )
    if corners != 3:
        raise ele.error(row, f"{corners} nodes per triangle, expected 3")
    layout = "triangle number, 3 corners" + (f", {n_attr} attributes" if n_attr else "")
    values, rows = ele.records(m, 4 + n_attr, "triangles", layout)
    ele.numbering(ele.integers(values[:, 0], rows, "triangle number"), rows, "triangle")
    triangles = np.stack([ele.integers(values[:, 1 + j], rows, "vertex number") for j in range(3)], axis=1) - first
    triangle_data = {f"{ATTRIBUTE}{i}": np.ascontiguousarray(values[:, 4 + i]) for i in range(n_attr if m else 0)}

    lines = np.zeros((0, 2), dtype=np.int64)
    line_data: dict[str, np.ndarray] = {}
    poly_path = companion(ele_path, ".poly")
    if poly_path.exists():
        lines, line_data = _segments(_File(poly_path, named=False), points, first)

    return MeshData(
        path=str(ele_path),
        points=points,
        triangles=triangles.astype(np.int64, copy=False),
        lines=lines,
        point_data=point_data,
        triangle_data=triangle_data,
        line_data=line_data,
        file_format="triangle",
    )


def _segments(poly: _File, node_points: np.ndarray, node_first: int) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    """The segments of a .poly (0-based) and their markers; its holes are read and checked."""
    points, first, _, n = poly.vertices()
    if n == 0:
        first = node_first
    elif points.shape != node_points.shape or points.view(np.uint64).tobytes() != node_points.view(np.uint64).tobytes():
        raise poly.error(
            None,
            f"lists {n} vertices that are not the .node's {len(node_points)}: "
            "its segments cannot be matched to the mesh (a .poly written by Triangle lists 0)",
        )
    (k, n_markers), row = poly.header("segment count", ["segments", "boundary markers"], [0, 0])
    if n_markers not in (0, 1):
        raise poly.error(row, f"{n_markers} boundary markers per segment, expected 0 or 1")
    values, rows = poly.records(
        k, 3 + n_markers, "segments", "segment number, endpoint, endpoint" + (", marker" if n_markers else "")
    )
    poly.numbering(poly.integers(values[:, 0], rows, "segment number"), rows, "segment")
    lines = np.stack([poly.integers(values[:, 1 + j], rows, "endpoint") for j in range(2)], axis=1) - first
    data = {MARKER: poly.integers(values[:, 3], rows, "boundary marker")} if n_markers else {}
    (h,), _ = poly.header("hole count", ["holes"], [0])
    holes, rows = poly.records(h, 3, "holes", "hole number, x, y")
    poly.numbering(poly.integers(holes[:, 0], rows, "hole number"), rows, "hole")
    return lines.reshape(-1, 2), data


# ---------------------------------------------------------------------------
# Writing


def _columns(data: Mapping[str, np.ndarray], length: int) -> list[np.ndarray]:
    """The ``triangle:attribute_i`` arrays of `data`, in order of i, as float64 columns."""
    found = []
    for key, value in data.items():
        if key.startswith(ATTRIBUTE) and key[len(ATTRIBUTE) :].isdigit():
            arr = np.asarray(value)
            if arr.shape == (length,) and arr.dtype.kind in "fiub":
                found.append((int(key[len(ATTRIBUTE) :]), arr.astype(np.float64)))
    return [arr for _, arr in sorted(found, key=lambda item: item[0])]


def _marker(data: Mapping[str, np.ndarray], length: int) -> np.ndarray | None:
    arr = np.asarray(data.get(MARKER, np.zeros(0)))
    if arr.shape == (length,) and arr.dtype.kind in "iub":
        return arr.astype(np.int64)
    return None


def _write_table(path: Path, header: str, ids: int, columns: list[np.ndarray], kinds: str) -> None:
    """A header line, one numbered line per row (``kinds``: one ``d`` or ``r`` per column), a comment."""
    with open(path, "wb") as f:
        f.write(header.encode("ascii"))
        if columns and len(columns[0]):
            row = "%d" + "".join(f" %{kind}" for kind in kinds) + "\n"
            write_rows(f, row, [np.arange(ids, ids + len(columns[0]), dtype=np.int64), *columns])
        f.write(b"# written by delcheck\n")


def write(
    paths: Mapping[str, Path],
    points: np.ndarray,
    triangles: np.ndarray,
    point_data: Mapping[str, np.ndarray] | None = None,
    triangle_data: Mapping[str, np.ndarray] | None = None,
    lines: np.ndarray | None = None,
    line_data: Mapping[str, np.ndarray] | None = None,
) -> None:
    """Write a mesh as Triangle's files, numbered from 1 as Triangle numbers them.

    Parameters
    ----------
    paths : mapping of ``".node"``, ``".ele"`` and optionally ``".poly"`` to Path
        The files to create or overwrite (:func:`delcheck.io.write_mesh`
        passes temporary files beside the targets). A ``.poly`` lists 0
        vertices (they are the ``.node``'s), the segments and 0 holes.
    points : ndarray of float64, shape (n, 2) or (n, 3)
        Written with the shortest repr that reads back bit for bit; a z column
        must be all zero (Triangle's files are 2D).
    triangles : ndarray of int, shape (m, 3)
        0-based, counter-clockwise (Triangle lists corners so).
    point_data, triangle_data : mapping, optional
        ``triangle:attribute_i`` columns become attributes, ``triangle:marker``
        the vertices' boundary markers; other arrays are not written.
    lines : ndarray of int, shape (k, 2), optional
        The segments, for the ``.poly``.
    line_data : mapping, optional
        ``triangle:marker``: the segments' boundary markers.

    Raises
    ------
    WriteError
        For points with a non-zero z, or an integer that does not fit int64.
    """
    pts = np.asarray(points, dtype=np.float64)
    if pts.ndim != 2 or pts.shape[1] not in (2, 3):
        raise WriteError(f"points must have shape (n, 2) or (n, 3), not {pts.shape}")
    if pts.shape[1] == 3 and np.any(pts[:, 2] != 0):
        raise WriteError("Triangle's .node holds 2D vertices: the points' non-zero z would be lost")
    n = len(pts)
    point_data, triangle_data, line_data = point_data or {}, triangle_data or {}, line_data or {}
    tris = np.asarray(triangles, dtype=np.int64).reshape(-1, 3)
    x, y = np.ascontiguousarray(pts[:, 0]), np.ascontiguousarray(pts[:, 1])

    attributes = _columns(point_data, n)
    marker = _marker(point_data, n)
    columns = [x, y, *attributes] + ([marker] if marker is not None else [])
    _write_table(
        paths[".node"],
        f"{n} 2 {len(attributes)} {int(marker is not None)}\n",
        1,
        columns,
        "rr" + "r" * len(attributes) + ("d" if marker is not None else ""),
    )

    attributes = _columns(triangle_data, len(tris))
    _write_table(
        paths[".ele"],
        f"{len(tris)} 3 {len(attributes)}\n",
        1,
        [tris[:, 0] + 1, tris[:, 1] + 1, tris[:, 2] + 1, *attributes],
        "ddd" + "r" * len(attributes),
    )

    if ".poly" in paths:
        segs = np.zeros((0, 2), dtype=np.int64) if lines is None else np.asarray(lines, dtype=np.int64).reshape(-1, 2)
        marker = _marker(line_data, len(segs))
        columns = [segs[:, 0] + 1, segs[:, 1] + 1] + ([marker] if marker is not None else [])
        with open(paths[".poly"], "wb") as f:
            f.write(f"0 2 0 0\n{len(segs)} {int(marker is not None)}\n".encode("ascii"))
            if len(segs):
                write_rows(
                    f,
                    "%d %d %d" + (" %d" if marker is not None else "") + "\n",
                    [np.arange(1, len(segs) + 1, dtype=np.int64), *columns],
                )
            f.write(b"0\n# written by delcheck\n")
