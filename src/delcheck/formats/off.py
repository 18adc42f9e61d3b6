"""Fast OFF reader and writer, equal to meshio's.

meshio's reader (``meshio/off/_off.py``) checks that the first line is ``OFF``,
skips blank and ``#`` lines, splits the next line on single spaces into
exactly three fields (vertex count, face count, anything), and then reads the
rest of the file as one stream of whitespace-separated numbers: ``3 n`` floats
for the vertices, then ``4 m`` integers for the faces, every face ``3 i j k``.
Line structure after the counts does not matter, and whatever follows the
``4 m`` face numbers is never looked at.

:func:`read` reproduces that stream reading on the whole buffer: it finds the
token boundaries with numpy, and parses the two token ranges with numpy's text
parser, the very function meshio's ``numpy.fromfile`` uses.

Notes
-----
Colors after a face (``3 0 1 2 255 0 0``) or a vertex shift meshio's stream:
it then reads the colors as the next face's numbers and fails ("Can only read
triangular faces") or reads garbage. The fast reader does exactly the same
(declining where meshio raises), so the two paths never disagree.

meshio parses with ``numpy.fromfile``, whose number scanner differs from
``float()`` in two ways: it rejects a point directly followed by the exponent
(``1.e5``) and accepts a dangling exponent (``1.5e``). Tokens of both kinds
are declined, so the values parsed here are those of both functions.

Declined (meshio decides): a file with non-ASCII bytes, negative or zero
vertex counts, numbers other than plain decimals (``nan``, ``inf``, hex,
``1.e5``), faces that are not triangles, header lines ending in a lone
carriage return (meshio cannot continue after them). Too few numbers for the counts (a truncated
file, or counts far larger than the file) is a
:class:`~delcheck.errors.ReadError`.

>>> import os, tempfile
>>> path = os.path.join(tempfile.mkdtemp(), "t.off")
>>> with open(path, "w") as f:
...     _ = f.write("OFF\\n# a triangle\\n\\n3 1 0\\n0 0 0\\n1 0 0 0 1 0\\n3 0 1 2\\n")
>>> m = read(path)
>>> m.points.tolist(), m.triangles.tolist()
([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]], [[0, 1, 2]])

Writing (:func:`write`) produces meshio's writer's bytes (``meshio/off/_off.py``)
but for the comment line: the counts line and a blank line, ``x y z`` lines with
each float as ``"{}".format`` of a numpy float64 (Python's ``repr``), then
``3 i j k`` lines; each of the two sections ends with a newline of its own, so
an empty one is a blank line, as meshio writes it.

>>> write(path, np.array([[0.5, 0.0, -0.0], [1e16, 1e-5, 2.0]]), np.zeros((0, 3), dtype=np.int64), {})
>>> open(path, "rb").read()
b'OFF\\n# written by delcheck\\n\\n2 0 0\\n\\n0.5 0.0 -0.0\\n1e+16 1e-05 2.0\\n\\n'
"""

from __future__ import annotations

import os
import re
from collections.abc import Mapping

import numpy as np

from delcheck.errors import ReadError
from delcheck.formats import (
    _Unsupported,
    check_text_points,
    check_text_triangles,
    parse_floats,
    parse_ints,
    token_positions,
    write_rows,
)
from delcheck.meshdata import MeshData

__all__ = ["read", "write"]

_LINE_END = re.compile(rb"\r\n|\r|\n")
_MAX_HEADER_LINES = 100_000


def read(path: str | os.PathLike[str]) -> MeshData:
    """Read an OFF file exactly as meshio does.

    Parameters
    ----------
    path : str or path-like

    Returns
    -------
    MeshData
        ``points`` float64 (n, 3); ``triangles`` int64 (m, 3); no lines, no
        ignored cells, no point or triangle data.

    Raises
    ------
    ReadError
        If the file holds fewer numbers than its counts need.
    _Unsupported
        For every variant left to meshio (see the module notes).
    """
    with open(path, "rb") as f:
        data = f.read()
    if not data.isascii():
        raise _Unsupported("non-ASCII bytes")
    n_verts, n_faces, pos = _header(data)

    body = np.frombuffer(data, np.uint8, offset=pos)
    need_v, need_f = 3 * n_verts, 4 * n_faces
    # Every number takes at least one byte and one separator.
    declared = f"header declares {n_verts} vertices and {n_faces} faces"
    if need_v + need_f > (len(body) + 1) // 2:
        raise ReadError(f"{declared}, the file holds at most {(len(body) + 1) // 2} numbers (truncated file?)")
    tokens = token_positions(body)
    if len(tokens) < need_v + need_f:
        raise ReadError(f"{declared}, {need_v + need_f} numbers, found {len(tokens)} (truncated file?)")
    stop_v = int(tokens[need_v]) if need_v < len(tokens) else len(body)
    stop_f = int(tokens[need_v + need_f]) if need_v + need_f < len(tokens) else len(body)
    text = data[pos : pos + stop_v]
    if b".e" in text or b".E" in text:
        raise _Unsupported("numbers like '1.e5', which numpy.fromfile (meshio's parser) rejects")
    points = parse_floats(text, need_v).reshape(n_verts, 3)
    faces = parse_ints(data[pos + stop_v : pos + stop_f], need_f).reshape(n_faces, 4)
    if not np.all(faces[:, 0] == 3):
        raise _Unsupported("faces that are not triangles (meshio raises)")

    return MeshData(
        path=str(path),
        points=points,
        triangles=np.ascontiguousarray(faces[:, 1:]),
        lines=np.zeros((0, 2), dtype=np.int64),
        ignored_cells={},
        point_data={},
        triangle_data={},
        file_format="off",
    )


def _header(data: bytes) -> tuple[int, int, int]:
    """Vertex count, face count and the offset of the first number, as meshio reads them."""
    line, pos = _readline(data, 0)
    if line.strip() != "OFF":
        raise _Unsupported("first line is not OFF")
    for _ in range(_MAX_HEADER_LINES):
        if pos >= len(data):
            raise _Unsupported("no counts line")
        line, pos = _readline(data, pos)
        line = line.strip()
        if line and line[0] != "#":
            break
    else:
        raise _Unsupported("header too long")
    if b"\r" in data[:pos].replace(b"\r\n", b""):
        # meshio's text file then reports a position numpy cannot seek to
        raise _Unsupported("header lines end in a lone carriage return")
    try:
        n_verts, n_faces, _ = line.split(" ")
        nv, nf = int(n_verts), int(n_faces)
    except ValueError:
        raise _Unsupported("counts line is not 'n m k'") from None
    if nv <= 0 or nf < 0:
        raise _Unsupported("non-positive counts")
    return nv, nf, pos


def _readline(data: bytes, pos: int) -> tuple[str, int]:
    """The line at `pos` without its universal-newline terminator, and where the next begins."""
    m = _LINE_END.search(data, pos)
    end, nxt = (m.start(), m.end()) if m else (len(data), len(data))
    return data[pos:end].decode("ascii"), nxt


# ---------------------------------------------------------------------------
# Writing


def write(
    path: str | os.PathLike[str],
    points: np.ndarray,
    triangles: np.ndarray,
    point_data: Mapping[str, np.ndarray],
) -> None:
    """Write OFF exactly as meshio 5.3.5 does, but for the comment line.

    Parameters
    ----------
    path : str or path-like
        Created or truncated.
    points : ndarray of float64, shape (n, 3)
        Finite, n > 0; each coordinate as Python's ``repr`` (meshio's
        ``"{}".format`` of a numpy float64 is that).
    triangles : ndarray of int32 or int64, shape (m, 3)
        Written as ``3 i j k`` lines.
    point_data : dict of str to ndarray
        Not written (OFF has none).

    Raises
    ------
    _Unsupported
        For other points or triangles (shapes, dtypes, non-finite coordinates,
        no points): meshio writes them.
    OSError
        If the file cannot be written.
    """
    pts = check_text_points(points)
    tris = check_text_triangles(triangles)
    with open(path, "wb") as f:
        f.write(f"OFF\n# written by delcheck\n\n{len(pts)} {len(tris)} 0\n\n".encode("ascii"))
        write_rows(f, "%r %r %r\n", [pts])
        if not len(tris):
            f.write(b"\n")  # meshio's "\n".join([]) + "\n"
        write_rows(f, "3 %d %d %d\n", [tris])
