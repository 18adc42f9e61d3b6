"""Fast readers and writers for OBJ, OFF and PLY, with meshio as the reference.

One module per format (:mod:`~delcheck.formats.obj`, :mod:`~delcheck.formats.off`,
:mod:`~delcheck.formats.ply`), each with a ``read(path)`` that parses the whole
file with numpy and returns exactly the :class:`~delcheck.meshdata.MeshData` that
:func:`delcheck.io.read_mesh` builds from meshio's reader for that format: the
same point coordinates (bit for bit: text is parsed by the very function
Python's ``float()`` uses), triangles, lines, ignored cell counts, point data
and triangle data, dtypes included.

A fast reader *declines* every variant it does not reproduce exactly (it raises
the internal :class:`_Unsupported`), and :func:`read` then returns ``None`` so
that the caller falls back to meshio. It raises
:class:`~delcheck.errors.ReadError` itself only where meshio would fail too and
the fast path can tell sooner and safely: a header that declares more data than
the file can hold (meshio would try to allocate it), a truncated file.

:mod:`~delcheck.formats.triangle` reads and writes Shewchuk's Triangle files
(``.node``, ``.ele``, ``.poly``), which meshio does not read: it is no fast
twin of a meshio reader, so :func:`delcheck.io.read_mesh` and
:func:`delcheck.io.write_mesh` call it directly and nothing falls back.
:mod:`~delcheck.formats.npy` reads a directory of ``points.npy``,
``triangles.npy`` and ``lines.npy`` (no file, so no extension to register);
:func:`delcheck.io.read_mesh` calls it for such a directory, and the
distributed readers share its header and shape checks.

:func:`write` writes OBJ, OFF and PLY (binary little-endian from the
arrays' buffers, in blocks; the text formats by ``%`` formatting blocks of
rows at once), producing the bytes meshio's own writers produce for the same data but for the header comment line (meshio's
version and time stamp; here ``written by delcheck``), so meshio reads them back
identically. Floats are written as meshio writes them, ``format(x, "")`` of a
numpy float, which numpy hands to Python's ``float.__format__``: the shortest
round-trip ``repr``, which ``%r`` of ``tolist()`` values gives too.
:func:`delcheck.io.write_mesh` uses it for triangles and plain point data with
finite coordinates only, which spares importing meshio and its
per-row Python loops; meshio writes everything else.

>>> import os, tempfile
>>> import numpy as np
>>> d = tempfile.mkdtemp()
>>> path = os.path.join(d, "t.obj")
>>> with open(path, "w") as f:
...     _ = f.write("v 0 0 0\\nv 1 0 0\\nv 0 1 0\\nv 1 1 0\\nf 1 2 3\\nf 1 2 4 3\\n")
>>> mesh = read(path, "obj")
>>> mesh.triangles.tolist(), mesh.ignored_cells
([[0, 1, 2]], {'quad': 1})
>>> read(path, "vtk") is None  # not a fast format: meshio's job
True
"""

from __future__ import annotations

import importlib
import itertools
import os
import warnings
from collections.abc import Mapping
from typing import TYPE_CHECKING, Any, BinaryIO

import numpy as np

from delcheck.errors import ReadError

if TYPE_CHECKING:  # pragma: no cover
    from delcheck.meshdata import MeshData

__all__ = ["FAST_READ_FORMATS", "FAST_WRITE_FORMATS", "read", "write"]

#: meshio format names with a fast reader.
FAST_READ_FORMATS = frozenset({"obj", "off", "ply"})

#: meshio format names with a fast writer.
FAST_WRITE_FORMATS = frozenset({"obj", "off", "ply"})


class _Unsupported(Exception):
    """A fast reader or writer declines: the caller falls back to meshio."""


def read(path: str | os.PathLike[str], file_format: str) -> MeshData | None:
    """Read `path` with the fast reader for `file_format`, or decline.

    Parameters
    ----------
    path : str or path-like
        An existing, non-empty regular file.
    file_format : str
        A meshio format name; only those in :data:`FAST_READ_FORMATS` are read.

    Returns
    -------
    MeshData or None
        The mesh, equal field by field to what :func:`delcheck.io.read_mesh`
        gets through meshio, with ``file_format`` set; ``None`` if the format
        or this variant of it is left to meshio.

    Raises
    ------
    ReadError
        For a file meshio cannot read either, found cheaply: header counts
        larger than the file can hold, a truncated file.
    """
    if file_format not in FAST_READ_FORMATS:
        return None
    module = importlib.import_module(f"delcheck.formats.{file_format}")
    try:
        with np.errstate(all="ignore"), warnings.catch_warnings():
            warnings.simplefilter("ignore")
            return module.read(path)
    except ReadError:
        raise
    except Exception:  # noqa: BLE001 - _Unsupported, or an unforeseen variant: meshio decides
        return None


def write(
    path: str | os.PathLike[str],
    file_format: str,
    points: np.ndarray,
    triangles: np.ndarray,
    point_data: Mapping[str, np.ndarray] | None = None,
    *,
    binary: bool = True,
) -> bool:
    """Write with a fast writer if there is one for this format and data.

    Parameters
    ----------
    path : str or path-like
        The file to create or overwrite (:func:`delcheck.io.write_mesh` passes
        its temporary file).
    file_format : str
        A meshio format name; only those in :data:`FAST_WRITE_FORMATS` are written.
    points : ndarray of float64, shape (n, 3)
        For the text writers (OBJ, OFF, ASCII PLY): finite, n > 0.
    triangles : ndarray of int32 (PLY) or int32/int64 (OBJ, OFF), shape (m, 3)
    point_data : dict of str to ndarray, optional
        Per-vertex arrays of length n. For PLY, one-dimensional numeric arrays
        are written as vertex properties and others are dropped, as meshio drops
        them; OFF ignores point data; OBJ ignores it but for ``obj:vn`` and
        ``obj:vt``, which it leaves to meshio.
    binary : bool, default True
        Binary or ASCII PLY; ignored by OBJ and OFF (text only).

    Returns
    -------
    bool
        True if the file was written, False if the caller must use meshio
        (nothing was written then).
    """
    if file_format not in FAST_WRITE_FORMATS:
        return False
    module = importlib.import_module(f"delcheck.formats.{file_format}")
    writer = (
        module.write_binary
        if file_format == "ply" and binary
        else module.write_ascii
        if file_format == "ply"
        else module.write
    )
    try:
        writer(path, points, triangles, point_data or {})
    except _Unsupported:
        return False
    return True


# ---------------------------------------------------------------------------
# Shared text writing

# Rows per block of the text writers: each block is one ``%`` formatting of a
# repeated row template (a few MB of text), then one write.
_TEXT_ROWS = 1 << 16


def check_text_points(points: np.ndarray) -> np.ndarray:
    """The points a text writer takes: float64 (n, 3), n > 0, all finite.

    Parameters
    ----------
    points : ndarray

    Returns
    -------
    ndarray of float64, shape (n, 3)

    Raises
    ------
    _Unsupported
        Otherwise (meshio writes ``nan`` and ``inf`` as Python spells them, and
        fails or writes an unreadable file without points: its job).
    """
    pts = np.asarray(points)
    if pts.ndim != 2 or pts.shape[1] != 3 or pts.dtype != np.float64:
        raise _Unsupported("points are not float64 (n, 3)")
    if len(pts) == 0:
        raise _Unsupported("no points")
    if not np.isfinite(pts).all():
        raise _Unsupported("non-finite coordinates")
    return pts


def check_text_triangles(triangles: np.ndarray, dtypes: tuple[Any, ...] = (np.int32, np.int64)) -> np.ndarray:
    """The triangles a text writer takes: shape (m, 3), one of `dtypes`.

    Raises
    ------
    _Unsupported
        Otherwise.
    """
    tris = np.asarray(triangles)
    if tris.ndim != 2 or tris.shape[1] != 3 or not any(tris.dtype == np.dtype(d) for d in dtypes):
        raise _Unsupported("triangles are not integer (m, 3) of the writer's type")
    return tris


def write_rows(f: BinaryIO, row: str, columns: list[np.ndarray], offset: int = 0) -> None:
    """Write one line per row: ``row % values``, in blocks of :data:`_TEXT_ROWS` rows.

    Parameters
    ----------
    f : binary file
    row : str
        A ``%`` template for one line, ending in a newline: ``%r`` for float
        columns (Python's ``repr``, which is meshio's ``"{}".format`` of a numpy
        float), ``%d`` for integer columns.
    columns : list of ndarray
        Either one 2-D array (every column of one type) or several 1-D arrays of
        equal length, float64 or integer.
    offset : int, default 0
        Added to the values of a single 2-D integer array (OBJ's 1-based
        indices), in its dtype as meshio's ``c + 1`` does.

    >>> import io
    >>> f = io.BytesIO()
    >>> write_rows(f, "%r %d\\n", [np.array([0.1, -0.0, 1e16]), np.array([1, 2, 3])])
    >>> f.getvalue()
    b'0.1 1\\n-0.0 2\\n1e+16 3\\n'
    """
    n = len(columns[0])
    full = row * _TEXT_ROWS
    for start in range(0, n, _TEXT_ROWS):
        stop = min(n, start + _TEXT_ROWS)
        if len(columns) == 1:
            block = columns[0][start:stop]
            values = (block + offset if offset else block).ravel().tolist()
        else:
            lists = [c[start:stop].tolist() for c in columns]
            values = list(itertools.chain.from_iterable(zip(*lists)))
        template = full if stop - start == _TEXT_ROWS else row * (stop - start)
        f.write((template % tuple(values)).encode("ascii"))


# ---------------------------------------------------------------------------
# Shared text parsing. All of it works on whole buffers with numpy; Python
# loops only run over header lines and over runs of same-kind lines.

_DIGITS = b"0123456789"
#: Bytes a decimal floating-point token may contain (no inf/nan/hex/underscores).
FLOAT_CHARS = _DIGITS + b"+-.eE"
#: Bytes a decimal integer token may contain.
INT_CHARS = _DIGITS + b"+-"
#: The whitespace numpy's text parser skips (C ``isspace``), minus \\v and \\f.
SPACE_CHARS = b" \t\r\n"

# The largest index magnitude trusted from numpy's integer parser, which
# saturates instead of failing; a mesh index this large is nonsense anyway.
_INT_LIMIT = 2**62


def parse_floats(text: bytes, count: int) -> np.ndarray:
    """Parse exactly `count` whitespace-separated decimal numbers as float64.

    Parameters
    ----------
    text : bytes
        Tokens made of :data:`FLOAT_CHARS`, separated by :data:`SPACE_CHARS`.
    count : int
        The number of tokens expected.

    Returns
    -------
    ndarray of float64, shape (count,)
        Each value is bit-identical to Python's ``float(token)``: numpy's text
        parser calls ``PyOS_string_to_double``, as ``float()`` does, and a token
        that does not parse whole stops the parse (which is then declined).

    Raises
    ------
    _Unsupported
        If a byte is outside those sets, a token is not a number, or the number
        of values is not `count`.

    >>> parse_floats(b" 1.5 -0 1e999\\n.5e-3", 4).tolist()
    [1.5, -0.0, inf, 0.0005]
    """
    if text.translate(None, FLOAT_CHARS + SPACE_CHARS):
        raise _Unsupported("a number with characters other than digits, signs, '.', 'e'")
    from .. import engine

    compiled = engine.core()
    if compiled is not None:  # the same parser as numpy's, without its per-token overhead
        values = np.empty(count, dtype=np.float64)
        if compiled.parse_floats(text, values) != count:
            raise _Unsupported(f"not {count} numbers, each parsing whole")
        return values
    values = _fromstring(text, np.float64)
    if len(values) != count:
        raise _Unsupported(f"{len(values)} numbers where {count} were expected")
    return values


def parse_ints(text: bytes, count: int) -> np.ndarray:
    """Parse exactly `count` whitespace-separated decimal integers as int64.

    Parameters
    ----------
    text : bytes
        Tokens made of :data:`INT_CHARS`, separated by :data:`SPACE_CHARS`.
    count : int

    Returns
    -------
    ndarray of int64, shape (count,)
        The values Python's ``int(token)`` gives (optional sign, leading zeros
        allowed), each of magnitude below 2**62.

    Raises
    ------
    _Unsupported
        If a token is not such an integer or the count differs.

    >>> parse_ints(b"3 +4 -5 007", 4).tolist()
    [3, 4, -5, 7]
    """
    if text.translate(None, INT_CHARS + SPACE_CHARS):
        raise _Unsupported("an integer with characters other than digits and signs")
    values = _fromstring(text, np.int64)
    if len(values) != count:
        raise _Unsupported(f"{len(values)} integers where {count} were expected")
    if count and (int(values.max()) >= _INT_LIMIT or int(values.min()) <= -_INT_LIMIT):
        raise _Unsupported("an integer too large to trust")
    return values


def _fromstring(text: bytes, dtype: Any) -> np.ndarray:
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # "could not be read to its end" is a warning in older numpy
        try:
            return np.fromstring(text, dtype=dtype, sep=" ")
        except (ValueError, DeprecationWarning) as exc:
            raise _Unsupported(f"not a number: {exc}") from None


def token_positions(a: np.ndarray) -> np.ndarray:
    """Offsets of the bytes that begin a token (whitespace is any byte <= 32).

    Parameters
    ----------
    a : ndarray of uint8, shape (k,)

    Returns
    -------
    ndarray of intp, shape (t,)
        Increasing.

    >>> token_positions(np.frombuffer(b"x ab  c\\nd", np.uint8)).tolist()
    [0, 2, 6, 8]
    """
    word = a > 32
    starts = np.flatnonzero(word[1:] & ~word[:-1]) + 1
    if len(a) and word[0]:
        starts = np.concatenate(([0], starts))
    return starts


def tokens_per_segment(a: np.ndarray, seg_starts: np.ndarray) -> np.ndarray:
    """How many tokens begin in each segment of a buffer: the counts of
    ``count_per_segment(token_positions(a), seg_starts)``, without the positions.

    Parameters
    ----------
    a : ndarray of uint8, shape (k,)
    seg_starts : ndarray of intp, shape (s,)
        As for :func:`count_per_segment`.

    Returns
    -------
    ndarray of int64, shape (s,)

    Notes
    -----
    Large buffers (:data:`delcheck.engine.COMPILED_TOKENS_MIN_BYTES`) take
    one compiled pass, with no array of token positions; the others, and
    every buffer on the numpy engine, the numpy functions.

    >>> tokens_per_segment(np.frombuffer(b"v 1 2\\nf 3\\n\\n", np.uint8), np.array([0, 6, 10])).tolist()
    [3, 2, 0]
    """
    from .. import engine

    compiled = engine.core() if len(a) >= engine.COMPILED_TOKENS_MIN_BYTES else None
    if compiled is None:
        return count_per_segment(token_positions(a), seg_starts)
    out = np.empty(len(seg_starts), dtype=np.int64)
    compiled.count_tokens(
        np.ascontiguousarray(a, dtype=np.uint8), np.ascontiguousarray(seg_starts, dtype=np.int64), out
    )
    return out


def count_per_segment(positions: np.ndarray, seg_starts: np.ndarray) -> np.ndarray:
    """How many of the sorted `positions` lie in each segment.

    Parameters
    ----------
    positions : ndarray of intp, shape (p,)
        Increasing offsets.
    seg_starts : ndarray of intp, shape (s,)
        Increasing start offsets; segment i is ``[seg_starts[i], seg_starts[i + 1])``
        and the last one runs to the end.

    Returns
    -------
    ndarray of int64, shape (s,)

    >>> count_per_segment(np.array([0, 2, 3]), np.array([0, 2, 4])).tolist()
    [1, 2, 0]
    """
    before = np.searchsorted(positions, seg_starts)
    return np.diff(np.append(before, len(positions))).astype(np.int64, copy=False)


def split_lines(a: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Start offsets and newline offsets of the lines of a buffer ending in ``\\n``.

    Parameters
    ----------
    a : ndarray of uint8, shape (k,)
        Must end with a newline byte (10).

    Returns
    -------
    starts, ends : ndarray of intp, shape (L,)
        Line i is ``a[starts[i]:ends[i]]``; ``a[ends[i]]`` is its newline.

    >>> s, e = split_lines(np.frombuffer(b"ab\\n\\nc\\n", np.uint8))
    >>> s.tolist(), e.tolist()
    ([0, 3, 4], [2, 3, 5])
    """
    ends = np.flatnonzero(a == 10)
    starts = np.empty_like(ends)
    if len(ends):
        starts[0] = 0
        starts[1:] = ends[:-1] + 1
    return starts, ends


def gather_lines(
    buf: bytes | bytearray, starts: np.ndarray, ends: np.ndarray, rows: np.ndarray
) -> tuple[bytes, np.ndarray]:
    """Concatenate some lines of a buffer (each with its newline).

    Parameters
    ----------
    buf : bytes or bytearray
    starts, ends : ndarray of intp, shape (L,)
        As returned by :func:`split_lines`.
    rows : ndarray of intp, shape (r,)
        Increasing line numbers to keep.

    Returns
    -------
    text : bytes
        The lines, in order; consecutive lines are copied as one slice.
    line_starts : ndarray of intp, shape (r,)
        Where each kept line begins in `text`.

    >>> b = b"v 1\\nx\\nv 2\\nv 3\\n"
    >>> s, e = split_lines(np.frombuffer(b, np.uint8))
    >>> gather_lines(b, s, e, np.array([0, 2, 3]))
    (b'v 1\\nv 2\\nv 3\\n', array([0, 4, 8]))
    """
    if len(rows) == 0:
        return b"", np.zeros(0, dtype=np.intp)
    lengths = ends[rows] - starts[rows] + 1
    line_starts = np.zeros(len(rows), dtype=np.intp)
    np.cumsum(lengths[:-1], out=line_starts[1:])
    breaks = np.flatnonzero(np.diff(rows) != 1) + 1
    first = np.concatenate(([0], breaks))
    last = np.concatenate((breaks - 1, [len(rows) - 1]))
    run_starts = starts[rows[first]].tolist()
    run_ends = (ends[rows[last]] + 1).tolist()
    view = memoryview(buf)
    if len(run_starts) == 1:
        return bytes(view[run_starts[0] : run_ends[0]]), line_starts
    return b"".join([view[s:e] for s, e in zip(run_starts, run_ends)]), line_starts
