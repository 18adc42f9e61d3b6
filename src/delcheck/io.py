"""Reading and writing meshes through meshio, quietly, safely and atomically.

:func:`read_mesh` turns any file meshio understands into a :class:`MeshData`
of flat numpy arrays (vertex coordinates exactly as stored, every ``triangle``
cell, every ``line`` cell as a constraint segment, and OBJ's ``l`` polylines,
which meshio drops, as segments too). Every failure becomes a
:class:`~delcheck.errors.ReadError` with a one-line message, and nothing that
meshio prints or warns reaches the user.

:func:`write_mesh` writes points and triangles in any meshio format, atomically
(a temporary file in the target directory, fsync, :func:`os.replace`), so the
target is either the complete new file or left as it was.

meshio is imported only when it is needed: OBJ, OFF and PLY files that the
fast readers of :mod:`delcheck.formats` take, and OBJ, OFF and PLY output
that its writers take, never import it; nor do Triangle's ``.node``/``.ele``/
``.poly`` files (:mod:`delcheck.formats.triangle`), which meshio does not read,
nor directories of ``.npy`` arrays (:mod:`delcheck.formats.npy`).

:func:`stdin_file` turns a mesh on standard input into a temporary file.

:func:`project_to_plane` gives the 2D coordinates a Delaunay check runs on.

>>> import os, tempfile
>>> import numpy as np
>>> d = tempfile.mkdtemp()
>>> pts = np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]])
>>> write_mesh(os.path.join(d, "t.ply"), pts, np.array([[0, 1, 2]]))
>>> mesh = read_mesh(os.path.join(d, "t.ply"))
>>> mesh.points.shape, mesh.triangles.tolist(), mesh.file_format
((3, 3), [[0, 1, 2]], 'ply')
>>> project_to_plane(mesh.points).kind
'planar'
"""

from __future__ import annotations

import builtins
import contextlib
import io
import os
import sys
import threading
import warnings
from collections.abc import Iterator, Mapping
from pathlib import Path
from typing import TYPE_CHECKING, Any, BinaryIO

import numpy as np

from delcheck import formats as _fast
from delcheck.errors import InternalError, ReadError, UsageError, WriteError
from delcheck.formats import gmsh as _gmsh
from delcheck.formats import npy as _npy
from delcheck.meshdata import MeshData, Projection, points_array, project_to_plane

if TYPE_CHECKING:  # pragma: no cover
    import meshio

__all__ = [
    "MeshData",
    "Projection",
    "read_mesh",
    "write_mesh",
    "StagedWrite",
    "project_to_plane",
    "stdin_file",
]


def _meshio() -> Any:
    """The meshio module, imported on first use.

    Reading OBJ, OFF and PLY files through the fast readers never needs it
    (importing meshio costs as much as reading a small mesh).
    """
    import meshio

    return meshio


def _meshio_tables() -> tuple[dict[str, Any] | None, dict[str, Any] | None]:
    """meshio's (readers, writers) by format name; (None, None) if this meshio lacks them."""
    _meshio()
    try:  # meshio's registry of readers and writers; public in spirit, private in name
        from meshio._helpers import _writer_map, reader_map
    except ImportError:  # pragma: no cover - a meshio without these tables
        return None, None
    return reader_map, _writer_map


# The extensions of the fast formats, exactly as meshio registers them (no
# other meshio extension ends in one of them; a test checks both), so that
# telling these formats apart does not import meshio.
_FAST_EXTENSIONS = {".obj": "obj", ".off": "off", ".ply": "ply"}

# Triangle's .ele (with its .node and .poly), read and written by delcheck.formats.triangle;
# meshio would take .ele for TetGen's 3D format.
_TRIANGLE = "triangle"
_TRIANGLE_EXTENSION = ".ele"

# Formats whose meshio writer breaks on (n, 2) points (OBJ indexes p[2]) or writes
# files its own reader cannot read back (binary PLY needs z, neuroglancer, WKT):
# these get a zero z column. The others either keep 2D points or pad them themselves.
_PAD_2D_FORMATS = frozenset({"obj", "ply", "off", "neuroglancer", "wkt"})

# Formats that write more than one file (tetgen: .node + .ele; XDMF: .xdmf + .h5):
# an atomic single-file replace cannot cover them.
_MULTI_FILE_FORMATS = frozenset({"tetgen", "xdmf"})

# meshio maps ".msh" to ["ansys", "gmsh"] and writes ANSYS by default; Gmsh is
# by far the more common meaning of ".msh", so it is tried (and written) first.
_PREFERRED_ORDER = {"gmsh": 0}

# Writers with a working ``binary`` option (MDPA and FLAC3D have one that fails).
_BINARY_OPTION_FORMATS = frozenset({"ply", "vtk", "vtu", "gmsh", "stl"})

_MAX_MESSAGE = 200

# Formats that store line cells beside triangles (OBJ and OFF cannot; Gmsh
# needs entity tags for a second cell block).
_LINE_FORMATS = frozenset({"ply", "vtk", "vtu"})


# ---------------------------------------------------------------------------
# Quiet meshio


# numpy 2 reprs scalars as "np.float64(0.5)"; meshio's ASCII Gmsh data and DOLFIN
# XML writers format numbers with repr() and would write that into the file.
_LEGACY_REPR: dict[str, Any] = {"legacy": "1.25"} if int(np.__version__.split(".")[0]) >= 2 else {}


@contextlib.contextmanager
def _quiet() -> Iterator[None]:
    """Swallow everything meshio prints (rich console on stderr, print on stdout) and warns."""
    sink = io.StringIO()
    with warnings.catch_warnings(), contextlib.redirect_stdout(sink), contextlib.redirect_stderr(sink):
        warnings.simplefilter("ignore")
        with np.errstate(all="ignore"), np.printoptions(**_LEGACY_REPR):
            yield


def _one_line(exc: BaseException, fmt: str = "") -> str:
    """A short, single-line description of an exception raised while handling `fmt`."""
    if isinstance(exc, UnicodeDecodeError):
        return "not a text file (invalid UTF-8)"
    if isinstance(exc, _EndOfFileLoop):
        return "unexpected end of file"
    text = " ".join(str(exc).split())
    if isinstance(exc, SystemExit) or not text:
        what = f"not a valid {fmt} file" if fmt else "failed"
        meshio = sys.modules.get("meshio")  # no meshio error without meshio
        meshio_errors = (meshio.ReadError, meshio.WriteError) if meshio is not None else ()
        plain = isinstance(exc, (SystemExit, *meshio_errors))
        text = what if plain else f"{what} ({type(exc).__name__})"
    elif isinstance(exc, (KeyError, IndexError, ValueError, TypeError, AssertionError, OSError)):
        text = f"{type(exc).__name__}: {text}"
    if len(text) > _MAX_MESSAGE:
        text = text[: _MAX_MESSAGE - 3] + "..."
    return text


# ---------------------------------------------------------------------------
# Guarding meshio's readers against endless loops at end of file.
#
# Several meshio readers skip blank or comment lines with ``while True: line =
# f.readline() ...``, which spins forever at end of file: a PLY file cut inside
# its header, an OFF file cut after "OFF", many truncated ANSYS, MDPA, Tecplot
# or Nastran files. While a read runs, the readers' ``open`` and ``open_file``
# are replaced by versions whose files raise after many consecutive empty reads.


class _EndOfFileLoop(BaseException):
    """A reader kept reading past the end of the file (BaseException, so no reader swallows it)."""


_EOF_LIMIT = 1000


class _EofCounter:
    def _count(self, result: Any) -> Any:
        if result:
            self._eof_hits = 0
        else:
            self._eof_hits = getattr(self, "_eof_hits", 0) + 1
            if self._eof_hits > _EOF_LIMIT:
                raise _EndOfFileLoop()
        return result


class _GuardedBinary(_EofCounter, io.BufferedReader):
    def readline(self, size: int | None = -1) -> bytes:
        return self._count(super().readline(size))

    def read(self, size: int | None = -1) -> bytes:
        data = super().read(size)
        return data if size == 0 else self._count(data)


class _GuardedText(_EofCounter, io.TextIOWrapper):
    def readline(self, size: int = -1) -> str:  # type: ignore[override]
        return self._count(super().readline(size))

    def read(self, size: int | None = -1) -> str:
        data = super().read(size)
        return data if size == 0 else self._count(data)


def _guarded_open(
    file: Any,
    mode: str = "r",
    buffering: int = -1,
    encoding: str | None = None,
    errors: str | None = None,
    newline: str | None = None,
    closefd: bool = True,
    opener: Any = None,
) -> Any:
    """:func:`open` for meshio's readers: read-only opens of paths get guarded files."""
    if any(c in mode for c in "wax+") or isinstance(file, int):
        return builtins.open(file, mode, buffering, encoding, errors, newline, closefd, opener)
    raw = io.FileIO(file, "r", closefd=closefd, opener=opener)
    try:
        size = buffering if buffering > 1 else io.DEFAULT_BUFFER_SIZE
        binary = _GuardedBinary(raw, buffer_size=size)
        if "b" in mode:
            return binary
        return _GuardedText(binary, encoding=encoding, errors=errors, newline=newline)
    except BaseException:
        raw.close()
        raise


@contextlib.contextmanager
def _guarded_open_file(path_or_buf: Any, mode: str = "r") -> Iterator[Any]:
    """meshio's ``open_file`` with :func:`_guarded_open`."""
    if ("r" in mode and hasattr(path_or_buf, "read")) or ("w" in mode and hasattr(path_or_buf, "write")):
        yield path_or_buf
    else:
        with _guarded_open(path_or_buf, mode) as f:
            yield f


_guard_lock = threading.Lock()
_guard_depth = 0
_guard_saved: list[tuple[Any, str, Any]] = []
_MISSING = object()


def _meshio_modules() -> list[Any]:
    return [
        m for name, m in list(sys.modules.items()) if m is not None and (name == "meshio" or name.startswith("meshio."))
    ]


@contextlib.contextmanager
def _eof_guard() -> Iterator[None]:
    """Install the guarded ``open``/``open_file`` in meshio's modules for the duration."""
    global _guard_depth
    with _guard_lock:
        if _guard_depth == 0:
            from meshio import _files

            for mod in _meshio_modules():
                if mod is _files:
                    continue
                if getattr(mod, "open_file", None) is _files.open_file:
                    _guard_saved.append((mod, "open_file", _files.open_file))
                    mod.open_file = _guarded_open_file
                _guard_saved.append((mod, "open", mod.__dict__.get("open", _MISSING)))
                mod.open = _guarded_open
        _guard_depth += 1
    try:
        yield
    finally:
        with _guard_lock:
            _guard_depth -= 1
            if _guard_depth == 0:
                while _guard_saved:
                    mod, name, old = _guard_saved.pop()
                    if old is _MISSING:
                        mod.__dict__.pop(name, None)
                    else:
                        setattr(mod, name, old)


# ---------------------------------------------------------------------------
# Formats


def _extension_formats(path: Path) -> tuple[str, list[str]]:
    """The (longest matching) extension of `path` and the meshio formats registered for it."""
    matched = path.suffix.lower()
    if matched in _FAST_EXTENSIONS:
        return matched, [_FAST_EXTENSIONS[matched]]
    if matched == _TRIANGLE_EXTENSION:
        return matched, [_TRIANGLE]
    table = _meshio().extension_to_filetypes
    ext = ""
    found: list[str] = []
    for suffix in reversed(path.suffixes):
        ext = (suffix + ext).lower()
        for fmt in table.get(ext, []):
            matched = ext
            if fmt not in found:
                found.append(fmt)
    found.sort(key=lambda f: _PREFERRED_ORDER.get(f, 1))
    return matched, found


def _read_with(fmt: str, path: Path) -> meshio.Mesh:
    readers, _ = _meshio_tables()
    if readers is not None:
        return readers[fmt](str(path))
    return _meshio().read(str(path), file_format=fmt)  # pragma: no cover


def _ply_header(path: Path) -> dict[str, int]:
    """Element counts declared in a PLY header (empty if the header cannot be parsed)."""
    counts: dict[str, int] = {}
    with builtins.open(path, "rb") as f:
        for _ in range(10000):
            line = f.readline(4096)
            if not line:
                return {}
            words = line.split()
            if words[:1] == [b"end_header"]:
                return counts
            if len(words) == 3 and words[0] == b"element":
                try:
                    counts[words[1].decode("ascii", "replace")] = int(words[2])
                except ValueError:
                    return {}
    return {}


def _as_index_array(data: Any, width: int, cell_type: str) -> np.ndarray:
    """Cell connectivity as int64 (k, width), values unchanged."""
    arr = np.asarray(data)
    if arr.size == 0:
        return np.zeros((0, width), dtype=np.int64)
    if arr.ndim != 2 or arr.shape[1] != width:
        raise ReadError(f"{cell_type} cells have shape {arr.shape}, expected (k, {width})")
    if arr.dtype.kind == "u" and arr.size and int(arr.max()) > np.iinfo(np.int64).max:
        raise ReadError(f"{cell_type} cell index too large")
    if arr.dtype.kind in "iub":
        return arr.astype(np.int64)
    if arr.dtype.kind == "f":
        if not np.all(np.isfinite(arr)) or not np.all(arr == np.round(arr)) or np.any(np.abs(arr) >= 2.0**63):
            raise ReadError(f"{cell_type} cell indices are not integers")
        return arr.astype(np.int64)
    raise ReadError(f"{cell_type} cell indices have type {arr.dtype}, expected integers")


def _to_meshdata(mesh: meshio.Mesh, path: Path, fmt: str) -> MeshData:
    points = np.asarray(mesh.points)
    if points.ndim != 2 or points.shape[0] == 0:
        raise ReadError("no vertices")
    if points.shape[1] not in (2, 3):
        raise ReadError(f"vertices have {points.shape[1]} coordinates, expected 2 or 3")
    if points.dtype.kind not in "fiu":
        raise ReadError(f"vertex coordinates have type {points.dtype}, expected numbers")
    points = np.array(points, dtype=np.float64, order="C", copy=True)

    triangles: list[np.ndarray] = []
    lines: list[np.ndarray] = []
    tri_blocks: list[int] = []
    ignored: dict[str, int] = {}
    n_cells = 0
    for i, block in enumerate(mesh.cells):
        n_cells += len(block.data)
        if block.type == "triangle":
            triangles.append(_as_index_array(block.data, 3, "triangle"))
            tri_blocks.append(i)
        elif block.type == "line":
            lines.append(_as_index_array(block.data, 2, "line"))
        else:
            if np.ndim(block.data) == 2 and np.shape(block.data)[1] == 0:
                raise ReadError("cells with no vertices (truncated or corrupt file)")
            ignored[block.type] = ignored.get(block.type, 0) + len(block.data)

    if fmt == "ply":
        # meshio silently returns fewer vertices or faces for some truncated PLY files.
        declared = _ply_header(path)
        if declared.get("vertex", len(points)) != len(points):
            raise ReadError(f"header declares {declared['vertex']} vertices, found {len(points)} (truncated file?)")
        if declared.get("face", n_cells) != n_cells:
            raise ReadError(f"header declares {declared['face']} faces, found {n_cells} (truncated file?)")

    triangle_data: dict[str, np.ndarray] = {}
    for key, per_block in mesh.cell_data.items():
        if len(per_block) != len(mesh.cells) or not tri_blocks:
            continue
        parts = [np.asarray(per_block[i]) for i in tri_blocks]
        if all(p.ndim >= 1 and len(p) == len(mesh.cells[i].data) for p, i in zip(parts, tri_blocks)):
            try:
                triangle_data[key] = np.concatenate(parts)
            except ValueError:
                continue

    return MeshData(
        path=str(path),
        points=points,
        triangles=np.concatenate(triangles) if triangles else np.zeros((0, 3), dtype=np.int64),
        lines=np.concatenate(lines) if lines else np.zeros((0, 2), dtype=np.int64),
        ignored_cells=ignored,
        point_data={k: np.asarray(v) for k, v in mesh.point_data.items()},
        triangle_data=triangle_data,
        file_format=fmt,
    )


def read_mesh(path: str | os.PathLike[str], file_format: str | None = None) -> MeshData:
    """Read a mesh file with meshio, quietly.

    Parameters
    ----------
    path : str or path-like
    file_format : str, optional
        A meshio format name (``"ply"``, ``"obj"``, ``"gmsh"``, ...). By default
        it is deduced from the extension; for ``.msh`` Gmsh is tried before ANSYS.

    Returns
    -------
    MeshData
        Points as float64 (n, 2) or (n, 3); triangles int64 (m, 3) and lines
        int64 (k, 2), indices kept exactly as stored.

    Raises
    ------
    ReadError
        With a one-line message (without the path), if the file is missing, a
        directory, unreadable, empty, of an unknown format, corrupt or truncated,
        or has no vertices, or vertices with other than 2 or 3 coordinates.

    Notes
    -----
    Nothing is printed and no warning escapes. Formats that store 3D points
    (OFF, VTK, Gmsh, ...) return (n, 3) even for a flat mesh: see
    :func:`project_to_plane`.

    OBJ, OFF and PLY files are parsed by :mod:`delcheck.formats` (numpy, with
    no Python loop per row), which gives the same MeshData as meshio and hands
    every variant it does not reproduce exactly back to meshio.

    An ``.ele`` path (or ``file_format="triangle"``) is Triangle's format,
    read by :mod:`delcheck.formats.triangle` with the ``.node`` and ``.poly``
    beside it (meshio would take ``.ele`` for TetGen's 3D format). For
    standard input see :func:`stdin_file`.

    A directory holding ``points.npy`` (with ``triangles.npy`` and optionally
    ``lines.npy``; or ``file_format="npy"``) is read by
    :mod:`delcheck.formats.npy`; any other directory is a ReadError.
    """
    p = Path(os.fspath(path))
    try:
        if not p.exists():
            raise ReadError("no such file")
        if p.is_dir():
            if file_format in (None, _npy.FORMAT) and _npy.is_npy_directory(p):
                return _npy.read(p)
            raise ReadError("is a directory, not a mesh file")
        if file_format == _npy.FORMAT:
            raise ReadError(
                f"is a file: the {_npy.FORMAT} format is a directory holding {_npy.POINTS} and {_npy.TRIANGLES}"
            )
        if not p.is_file():
            raise ReadError("not a regular file")
        with builtins.open(p, "rb") as f:
            empty = f.read(1) == b""
    except ReadError:
        raise
    except PermissionError:
        raise ReadError("permission denied") from None
    except OSError as exc:
        raise ReadError(f"cannot open: {exc.strerror or _one_line(exc)}") from None
    if empty:
        raise ReadError("empty file")

    if file_format is not None:
        own = file_format in _fast.FAST_READ_FORMATS or file_format == _TRIANGLE
        readers = None if own else _meshio_tables()[0]
        if readers is not None and file_format not in readers:
            raise ReadError(f"unknown format {file_format!r}")
        candidates = [file_format]
    else:
        ext, candidates = _extension_formats(p)
        if not candidates:
            raise ReadError(f"unknown file extension {ext!r}" if ext else "no file extension to tell the format")

    if candidates == [_TRIANGLE]:  # several files: the .ele names the .node and .poly beside it
        from delcheck.formats import triangle

        return triangle.read(p)

    failures: list[tuple[str, str]] = []
    for fmt in candidates:
        try:
            fast = _fast.read(p, fmt)  # OBJ, OFF, PLY: numpy readers equal to meshio's; None = use meshio
            if fast is not None:
                return fast
            # Gmsh: sparse node tags renumbered first (meshio would allocate max(tag) entries)
            with _quiet(), _eof_guard(), _gmsh.readable(p) if fmt == "gmsh" else contextlib.nullcontext(p) as src:
                mesh = _read_with(fmt, src)
            data = _to_meshdata(mesh, p, fmt)
            if fmt == "obj":  # meshio drops OBJ's l (polyline) lines; the fast reader keeps them too
                from delcheck.formats import obj

                data.lines = np.concatenate([data.lines, obj.read_polylines(p)])
            return data
        except _gmsh.GmshRefused:
            raise  # certainly a Gmsh file: its own message, not "not a valid gmsh or ansys file"
        except ReadError as exc:  # ours, from _to_meshdata
            failures.append((fmt, str(exc)))
        except (Exception, SystemExit, _EndOfFileLoop) as exc:
            failures.append((fmt, _one_line(exc, fmt)))
    generic = {fmt: reason == f"not a valid {fmt} file" for fmt, reason in failures}
    if len(failures) == 1:
        fmt, reason = failures[0]
        raise ReadError(reason if generic[fmt] else f"not a valid {fmt} file: {reason}")
    names = " or ".join(fmt for fmt, _ in failures)
    details = "; ".join(f"{fmt}: {reason}" for fmt, reason in failures if not generic[fmt])
    raise ReadError(f"not a valid {names} file" + (f" ({details})" if details else ""))


@contextlib.contextmanager
def stdin_file(stream: BinaryIO, file_format: str) -> Iterator[Path]:
    """A mesh arriving on a stream (standard input), as a file that :func:`read_mesh` reads.

    The stream is copied whole, in 1 MB blocks and byte for byte (binary PLY,
    VTK, Gmsh, ... arrive intact), into a file in a new private temporary
    directory, which is removed when the block ends. A file, rather than a
    buffer in memory, because most of meshio's readers take a path only; it
    also keeps the memory use that of reading the same file from disk.

    Parameters
    ----------
    stream : binary file
        Read to its end (``sys.stdin.buffer``).
    file_format : str
        The format of the data (a stream has no extension to tell it); the
        copy gets that format's usual extension.

    Yields
    ------
    Path
        The copy; pass ``file_format`` to :func:`read_mesh` too.

    Raises
    ------
    ReadError
        For Triangle's format (several files: it cannot come on one stream),
        a stream that is a terminal, or a copy that fails (disk full).
    """
    if file_format == _TRIANGLE:
        raise ReadError(
            "Triangle's format is several files (.node, .ele, .poly) and cannot come on one stream: "
            "give the .ele's path"
        )
    if file_format == _npy.FORMAT:
        raise ReadError("a directory of .npy arrays cannot come on one stream: give the directory's path")
    with contextlib.suppress(AttributeError, ValueError, OSError):
        if stream.isatty():
            raise ReadError("standard input is a terminal: pipe a mesh into it (cat mesh.ply | delcheck ...)")
    extension = {fmt: ext for ext, fmt in _FAST_EXTENSIONS.items()}.get(file_format)
    if extension is None:
        registered = [ext for ext, fmts in _meshio().extension_to_filetypes.items() if file_format in fmts]
        extension = registered[0] if registered else ""
    import shutil  # here and in the writers, not at the top: reading a file needs none of them
    import tempfile

    directory = Path(tempfile.mkdtemp(prefix="delcheck-stdin-"))
    try:
        path = directory / ("stdin" + extension)
        try:
            with builtins.open(path, "wb") as f:
                shutil.copyfileobj(stream, f, 1 << 20)
        except OSError as exc:
            raise ReadError(f"cannot copy standard input to {directory}: {exc.strerror or _one_line(exc)}") from None
        yield path
    finally:
        shutil.rmtree(directory, ignore_errors=True)


# ---------------------------------------------------------------------------
# Writing


def _write_format(path: Path, file_format: str | None) -> str:
    fmt = file_format if file_format is not None else _FAST_EXTENSIONS.get(path.suffix.lower())
    if fmt == _npy.FORMAT:
        raise WriteError(
            "delcheck does not write directories of .npy arrays: give a mesh file (such as out.ply) to write"
        )
    if fmt == _TRIANGLE or (file_format is None and path.suffix.lower() == _TRIANGLE_EXTENSION):
        return _TRIANGLE
    if fmt is not None and fmt in _FAST_EXTENSIONS.values():
        return fmt  # meshio writes these (a test checks): no need to import it to tell
    writers = _meshio_tables()[1] or {}
    if file_format is not None:
        fmt = file_format
    else:
        ext, found = _extension_formats(path)
        found = [f for f in found if f in writers]
        if not found:
            raise WriteError(
                f"unknown output format for extension {ext!r}" if ext else "no file extension to tell the output format"
            )
        fmt = found[0]
    if fmt not in writers:
        raise WriteError(f"unknown output format {fmt!r}")
    if fmt in _MULTI_FILE_FORMATS:
        raise WriteError(f"format {fmt!r} writes several files and cannot be written atomically")
    return fmt


def _create_temp(directory: Path, name: str, suffix: str) -> Path:
    """Create an empty, new file next to the target (mode 0666 minus umask)."""
    import secrets

    for _ in range(100):
        tmp = directory / f".{name}.{secrets.token_hex(4)}.tmp{suffix}"
        try:
            fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666)
        except FileExistsError:
            continue
        os.close(fd)
        return tmp
    raise FileExistsError(f"cannot create a temporary file in {directory}")  # pragma: no cover


def _fsync_path(path: Path, directory: bool = False) -> None:
    flags = os.O_RDONLY | (getattr(os, "O_DIRECTORY", 0) if directory else 0)
    try:
        fd = os.open(path, flags)
    except OSError:
        if directory:
            return  # not possible everywhere (Windows); best effort
        raise
    try:
        os.fsync(fd)
    except OSError:
        if not directory:
            raise
    finally:
        os.close(fd)


# Writers whose files read back bit for bit: points (the columns written) and triangles are
# compared exactly. The others (float32, fixed-width or 12-digit coordinates, no shared
# vertices: STL, neuroglancer, Nastran, ASCII VTU, WKT, ...) must read back with as many
# triangles, and the triangles' coordinates within float32 rounding.
_EXACT_READBACK = frozenset({"obj", "ply", "off", "vtk", "vtk42", "vtk51", "vtu", "gmsh", "gmsh22", "medit"})
_READ_AS = {"gmsh22": "gmsh", "vtk42": "vtk", "vtk51": "vtk"}  # writer name -> reader name


def _same_floats(a: np.ndarray, b: np.ndarray) -> bool:
    return a.shape == b.shape and np.array_equal(a, b, equal_nan=True) and np.array_equal(np.signbit(a), np.signbit(b))


def _check_written(tmp: Path, fmt: str, points: np.ndarray, triangles: np.ndarray, binary: bool) -> None:
    """Read back the file meshio wrote; :class:`~delcheck.errors.InternalError` unless it holds
    ``points`` and ``triangles`` (a meshio writer may write a file its own reader rejects or
    reads differently, so nothing is renamed into place unread)."""
    reader = _READ_AS.get(fmt, fmt)
    readers = _meshio_tables()[0]
    if readers is not None and reader not in readers:
        return  # a format meshio writes but cannot read (SVG)
    try:
        back = read_mesh(tmp, file_format=reader)
    except ReadError as exc:
        raise InternalError(f"the {fmt} file written does not read back: {exc}") from None
    d = points.shape[1]
    got, want = back.points, points
    if fmt in _EXACT_READBACK and not (fmt == "vtu" and not binary):
        same = (
            got.shape[0] == len(want)
            and got.shape[1] >= d
            and _same_floats(got[:, :d], want)
            and not got[:, d:].any()
            and np.array_equal(back.triangles, triangles)
        )
    else:
        same = len(back.triangles) == len(triangles)
        if same and back.triangles.size and int(back.triangles.max()) < len(got) and back.triangles.min() >= 0:
            a, b = got[back.triangles][..., :2], want[triangles][..., :2]
            with np.errstate(all="ignore"):
                same = bool(np.allclose(a, b, rtol=1e-6, atol=0.0, equal_nan=True))
    if not same:
        raise InternalError(
            f"the {fmt} file written does not read back as the mesh meant "
            f"({len(back.points)} points, {len(back.triangles)} triangles read back)"
        )


def _write_fast(
    tmp: Path,
    fmt: str,
    pts: np.ndarray,
    blocks: list[tuple[str, np.ndarray]],
    pdata: dict[str, np.ndarray],
    cell_data: dict[str, list[np.ndarray]],
    binary: bool,
) -> bool:
    """Write with :func:`delcheck.formats.write` (OBJ, OFF, PLY) if it takes this data; False: use meshio.

    The fast writers produce meshio's bytes (but for the comment line), which
    meshio reads back as the same arrays; they take triangles, finite
    coordinates and one-dimensional point data only (no cell data, no lines).
    """
    if len(blocks) != 1 or cell_data:
        return False
    return _fast.write(tmp, fmt, pts, blocks[0][1], pdata, binary=binary)


def write_mesh(
    path: str | os.PathLike[str],
    points: np.ndarray,
    triangles: np.ndarray,
    *,
    point_data: Mapping[str, np.ndarray] | None = None,
    triangle_data: Mapping[str, np.ndarray] | None = None,
    file_format: str | None = None,
    binary: bool = True,
    lines: np.ndarray | None = None,
    commit: bool = True,
    line_data: Mapping[str, np.ndarray] | None = None,
) -> StagedWrite | None:
    """Write a triangle mesh atomically, in any format meshio writes.

    Parameters
    ----------
    path : str or path-like
        The target; its extension picks the format unless `file_format` is given
        (``.msh`` means Gmsh 4.1).
    points : array_like of float, shape (n, 2) or (n, 3)
        Written as float64. For OBJ, PLY, OFF, neuroglancer and WKT (whose
        meshio writers or readers need three coordinates) 2D points get a zero
        z column; most other formats pad them themselves.
    triangles : array_like of int, shape (m, 3)
    point_data : dict of str to array_like, optional
        Arrays of length n. Formats that cannot store some of them (OBJ, OFF;
        PLY for multi-component arrays) drop them.
    triangle_data : dict of str to array_like, optional
        Arrays of length m, written as cell data where the format supports it.
    file_format : str, optional
        A meshio format name (``"ply"``, ``"obj"``, ``"off"``, ``"vtk"``,
        ``"gmsh"``, ...), overriding the extension.
    binary : bool, default True
        Binary or ASCII output for PLY, VTK, VTU, Gmsh and STL; ignored by the
        other formats (which write their own default).
    lines : array_like of int, shape (k, 2), optional
        Line cells (constraint segments), written where the format stores them
        beside triangles (PLY, VTK, VTU, Triangle's ``.poly``); the other
        formats drop them.
    line_data : dict of str to array_like, optional
        Arrays of length k: Triangle's segment markers (``triangle:marker``);
        the other formats ignore them.
    commit : bool, default True
        With False, the file is written and flushed under its temporary name
        only, and a :class:`StagedWrite` is returned: its
        :meth:`~StagedWrite.commit` renames it over the target (for a caller
        that decides later whether the file may replace the target).

    Returns
    -------
    StagedWrite or None
        The staged file with ``commit=False``; None otherwise.

    Raises
    ------
    WriteError
        If the directory does not exist or is not writable, the format is
        unknown (or writes several files: tetgen, XDMF), or meshio fails.
        The target is then left untouched and no temporary file remains.
    InternalError
        If the file meshio wrote does not read back with the points and
        triangles meant (checked before the rename: nothing is written).
    UsageError
        If the arrays do not have the shapes above (a ``ValueError`` too).

    Notes
    -----
    The data is written to a new file in the target's directory, flushed to
    disk and renamed over the target; on any failure, ``KeyboardInterrupt``
    included, the temporary file is removed. A symlink target is followed.

    A path ending in ``.ele`` (or ``file_format="triangle"``) writes Triangle's
    files: ``A.node`` and ``A.ele`` beside each other, and ``A.poly`` with
    the segments when there are any or when ``A.poly`` exists already (so
    that no stale ``.poly`` is left beside the new mesh). Each file is
    replaced atomically, the ``.ele`` last; the set of them is not one
    atomic step.

    Coordinates round-trip exactly (float64) through OBJ, PLY, OFF, VTK, binary
    VTU, Gmsh, Medit, Tecplot, Abaqus, ANSYS, Netgen and DOLFIN XML. They do
    not through ASCII VTU (12 digits), Nastran (fixed width), STL and
    neuroglancer (float32); STL and WKT also do not keep shared vertices.
    """
    pts = points_array(points, dims=(2, 3))
    tris = np.asarray(triangles)
    if tris.size == 0:
        tris = np.zeros((0, 3), dtype=np.int64)
    if tris.ndim != 2 or tris.shape[1] != 3:
        raise UsageError(f"triangles must have shape (m, 3), not {tris.shape}")
    if tris.dtype.kind not in "iu":
        raise UsageError(f"triangles must be integers, not {tris.dtype}")
    tris = tris.astype(np.int64, copy=False)
    pdata = {str(k): np.asarray(v) for k, v in (point_data or {}).items()}
    for key, value in pdata.items():
        if value.ndim == 0 or len(value) != len(pts):
            raise UsageError(f"point_data[{key!r}] has length {value.shape[:1]}, expected {len(pts)}")
    cdata = {str(k): np.asarray(v) for k, v in (triangle_data or {}).items()}
    for key, value in cdata.items():
        if value.ndim == 0 or len(value) != len(tris):
            raise UsageError(f"triangle_data[{key!r}] has length {value.shape[:1]}, expected {len(tris)}")

    target = Path(os.fspath(path))
    if target.is_symlink():
        target = Path(os.path.realpath(target))
    directory = target.parent
    if not directory.is_dir():
        raise WriteError(f"directory does not exist: {directory}")
    if target.is_dir():
        raise WriteError("is a directory")
    fmt = _write_format(target, file_format)
    if fmt == _TRIANGLE:
        return _write_triangle(target, pts, tris, pdata, cdata, lines, line_data, commit)
    if fmt == "dolfin-xml" and cdata:
        raise WriteError("dolfin-xml writes triangle data to separate files: cannot be written atomically")

    if fmt == "gmsh":  # meshio's Gmsh 4.1 writer needs consistent tags to write a readable file
        pdata, cdata = _gmsh.writable_tags(fmt, pdata, cdata)
    if fmt in _PAD_2D_FORMATS and pts.shape[1] == 2:
        pts = np.column_stack([pts, np.zeros(len(pts))])
    if fmt == "ply":
        # meshio casts int64 to int32 with a warning: do it ourselves, checked
        if tris.size and (tris.min() < np.iinfo(np.int32).min or tris.max() > np.iinfo(np.int32).max):
            raise WriteError("vertex indices do not fit in PLY's 32-bit integers")
        tris = tris.astype(np.int32)

    blocks = [("triangle", tris)]
    segments = np.zeros((0, 2), dtype=tris.dtype) if lines is None else np.asarray(lines).reshape(-1, 2)
    if len(segments) and fmt in _LINE_FORMATS:
        blocks.append(("line", segments.astype(tris.dtype)))
    cell_data = {k: [v] + [np.zeros(len(segments), dtype=v.dtype)] * (len(blocks) - 1) for k, v in cdata.items()}
    kwargs: dict[str, Any] = {"binary": bool(binary)} if fmt in _BINARY_OPTION_FORMATS else {}

    try:
        tmp = _create_temp(directory, target.name, _extension_formats(target)[0])
    except PermissionError:
        raise WriteError(f"permission denied: cannot create files in {directory}") from None
    except OSError as exc:
        raise WriteError(f"cannot create a file in {directory}: {exc.strerror or _one_line(exc)}") from None

    try:
        try:
            if not _write_fast(tmp, fmt, pts, blocks, pdata, cell_data, bool(binary)):
                meshio = _meshio()
                mesh = meshio.Mesh(pts, blocks, point_data=pdata, cell_data=cell_data)
                with _quiet():
                    meshio.write(str(tmp), mesh, file_format=fmt, **kwargs)
                _check_written(tmp, fmt, pts, tris, bool(binary))  # meshio's file must hold what was meant
            _fsync_path(tmp)
            if not commit:
                return StagedWrite(tmp, target)
            os.replace(tmp, target)
        except InternalError:
            raise
        except (Exception, SystemExit) as exc:
            if isinstance(exc, PermissionError):
                raise WriteError(f"permission denied: {target}") from None
            raise WriteError(f"cannot write {fmt}: {_one_line(exc)}") from None
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise
    _fsync_path(directory, directory=True)
    return None


def _write_triangle(
    target: Path,
    pts: np.ndarray,
    tris: np.ndarray,
    pdata: dict,
    cdata: dict,
    lines: np.ndarray | None,
    line_data: Mapping[str, np.ndarray] | None,
    commit: bool,
) -> StagedWrite | None:
    """Triangle's ``.node``, ``.ele`` (and ``.poly``) under temporary names beside the targets, then renamed."""
    from delcheck.formats import triangle

    segments = np.zeros((0, 2), dtype=np.int64) if lines is None else np.asarray(lines).reshape(-1, 2)
    ldata = {str(k): np.asarray(v) for k, v in (line_data or {}).items()}
    targets = {
        ".node": triangle.companion(target, ".node"),
        ".ele": target,
        ".poly": triangle.companion(target, ".poly"),
    }
    if not len(segments) and not targets[".poly"].exists():
        del targets[".poly"]
    for path in targets.values():
        if path.is_dir():
            raise WriteError(f"{path.name} is a directory")
    directory, stem = target.parent, triangle.companion(target, "").name
    temps: dict[str, Path] = {}
    import secrets

    try:
        try:
            for _ in range(100):  # one random stem for all, so the temporary .ele names its .node
                base = f".{stem}.{secrets.token_hex(4)}.tmp"
                if not any((directory / (base + ext)).exists() for ext in targets):
                    break
            for ext in targets:
                temps[ext] = _create_temp_exact(directory / (base + ext))
        except PermissionError:
            raise WriteError(f"permission denied: cannot create files in {directory}") from None
        except OSError as exc:
            raise WriteError(f"cannot create a file in {directory}: {exc.strerror or _one_line(exc)}") from None
        try:
            triangle.write(temps, pts, tris, pdata, cdata, segments, ldata)
            for tmp in temps.values():
                _fsync_path(tmp)
        except WriteError:
            raise
        except (Exception, SystemExit) as exc:
            raise WriteError(f"cannot write triangle: {_one_line(exc)}") from None
        # The .ele goes last: it names the others, so a reader never finds a new .ele with old companions.
        staged = StagedWrite(
            temps[".ele"], targets[".ele"], others=[(temps[ext], targets[ext]) for ext in temps if ext != ".ele"]
        )
    except BaseException:
        for tmp in temps.values():
            with contextlib.suppress(OSError):
                os.unlink(tmp)
        raise
    if not commit:
        return staged
    staged.commit()
    return None


def _create_temp_exact(path: Path) -> Path:
    fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666)
    os.close(fd)
    return path


class StagedWrite:
    """A mesh file written under a temporary name beside its target (``write_mesh(..., commit=False)``).

    Nothing replaces the target until :meth:`commit`; :meth:`discard` (or
    leaving a ``with`` block without committing) removes the file.

    Attributes
    ----------
    path : Path
        The temporary file, in the target's directory.
    target : Path
        Where :meth:`commit` puts it (a symlink's target).
    others : list of (Path, Path)
        Further (temporary file, target) pairs, renamed before `path`
        (Triangle's ``.node`` and ``.poly`` beside its ``.ele``).
    """

    def __init__(self, path: Path, target: Path, others: list[tuple[Path, Path]] | None = None):
        self.path, self.target = path, target
        self.others = list(others or [])
        self._done = False

    def commit(self) -> None:
        """Rename the file over the target (atomically) and flush the directory.

        Raises
        ------
        WriteError
            If the rename fails (the file is then removed), or after
            :meth:`commit` or :meth:`discard`.
        """
        if self._done:
            raise WriteError(f"the staged write of {self.target} was already committed or discarded")
        pending = [*self.others, (self.path, self.target)]
        while pending:
            tmp, target = pending[0]
            try:
                os.replace(tmp, target)
            except OSError as exc:
                self._done = True
                for left, _ in pending:
                    with contextlib.suppress(OSError):
                        os.unlink(left)
                raise WriteError(f"cannot write {target}: {exc.strerror or _one_line(exc)}") from None
            pending.pop(0)
        self._done = True
        _fsync_path(self.target.parent, directory=True)

    def discard(self) -> None:
        """Remove the file unless it was committed; a no-op after either."""
        if not self._done:
            self._done = True
            for tmp in [self.path, *(t for t, _ in self.others)]:
                with contextlib.suppress(OSError):
                    os.unlink(tmp)

    def __enter__(self) -> StagedWrite:
        return self

    def __exit__(self, *exc) -> None:
        self.discard()


def write_atomic(out: Path, write) -> Path:
    """Call ``write(handle)`` on a temporary file beside ``out``, then rename it to ``out``.

    The file gets the mode of the file it replaces, or 0644; on any failure
    nothing is left behind and :class:`~delcheck.errors.WriteError` is raised.
    """
    import tempfile

    out = Path(out)
    directory = out.parent if str(out.parent) else Path(".")
    if not directory.is_dir():
        raise WriteError(f"cannot write {str(out)!r}: no directory {str(directory)!r}")
    fd, tmp = None, None
    try:
        fd, tmp = tempfile.mkstemp(prefix=f".{out.name}.", suffix=out.suffix, dir=directory)
        with os.fdopen(fd, "wb") as handle:
            fd = None
            write(handle)
        # mkstemp makes the file private (0600): give it the mode of the file it
        # replaces, or the usual 0644.
        os.chmod(tmp, out.stat().st_mode & 0o777 if out.exists() else 0o644)
        os.replace(tmp, out)
        tmp = None
    except OSError as exc:
        raise WriteError(f"cannot write {str(out)!r}: {exc.strerror or exc}") from exc
    finally:
        if fd is not None:
            os.close(fd)
        if tmp is not None and os.path.exists(tmp):
            os.unlink(tmp)
    return out
