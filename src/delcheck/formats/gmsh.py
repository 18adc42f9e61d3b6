"""Gmsh ``.msh`` files with sparse node tags, read in memory proportional to the file.

Gmsh allows node tags to be sparse (any positive integers). meshio's Gmsh
readers turn tags into indices through a dense array of ``max(tag) + 1``
entries, so one node tag of 2**31 - 1 in a 166-byte file makes them allocate
and fill 8 to 16 GB. :func:`readable` looks at the node tags first, the way
meshio's readers will parse them, and

* hands the file to meshio unchanged when the tags are dense enough (the
  normal case: ``max(tag) <= 2 n + 2**20`` for n nodes, which costs meshio at
  most a few bytes per node more than the nodes themselves);
* for sparse tags in an ASCII Gmsh 2.2 or 4.1 file, writes a copy whose node
  tags are renumbered 1..u in the order of the tags (u distinct tags),
  element node references mapped alike and every other byte kept, and hands
  that to meshio (the same mesh: vertices in file order, coordinates as
  written);
* refuses the other sparse files (binary Gmsh 4.x, Gmsh 4.0, several
  ``$Nodes`` or ``$Elements`` sections, tags that are not integers) with a
  :class:`GmshRefused` error naming the problem;
* refuses a Gmsh 4 ``$Nodes`` section whose header declares more nodes than
  its blocks hold: meshio allocates the declared number with ``np.empty`` and
  would take the unfilled rows, uninitialised memory, for tags and points.

The scan follows meshio's own parse (section by section, the same tokens);
what meshio would reject before it reaches ``$Elements`` is left to meshio.
It costs a fraction of meshio's read: nothing for binary files beyond reading
the tag arrays, one numeric parse of the ``$Nodes`` section for ASCII ones.

>>> import os, tempfile
>>> d = tempfile.mkdtemp()
>>> path = os.path.join(d, "sparse.msh")
>>> with open(path, "w") as f:
...     _ = f.write("$MeshFormat\\n2.2 0 8\\n$EndMeshFormat\\n$Nodes\\n3\\n1 0 0 0\\n2 1 0 0\\n"
...                 "2147483647 0 1 0\\n$EndNodes\\n$Elements\\n1\\n1 2 2 0 1 1 2 2147483647\\n$EndElements\\n")
>>> with readable(path) as source:
...     print(open(source).read().split("$Nodes")[1].split("$EndElements")[0].split())
['3', '1', '0', '0', '0', '2', '1', '0', '0', '3', '0', '1', '0', '$EndNodes', '$Elements', '1', '1', '2', '2', '0', '1', '1', '2', '3']
"""

from __future__ import annotations

import contextlib
import mmap
import os
import warnings
from collections.abc import Iterator
from pathlib import Path

import numpy as np

from delcheck.errors import ReadError

__all__ = ["readable", "GmshRefused", "dense_enough", "writable_tags"]

#: Tags up to ``2 n + SLACK`` are read by meshio directly (its dense array: 8 bytes a tag).
SLACK = 1 << 20

# meshio's version dispatch (gmsh/main.py): exact strings first, then the major version.
_VERSIONS = {"2": "2.2", "2.2": "2.2", "4.0": "4.0", "4": "4.1", "4.1": "4.1"}
_MAJOR = {"2": "2.2", "4": "4.1"}


class GmshRefused(ReadError):
    """A Gmsh file refused before meshio reads it: node tags too sparse to be read in bounded
    memory, in a variant that is not renumbered (binary Gmsh 4.x, Gmsh 4.0, several node or
    element sections), or a Gmsh 4 ``$Nodes`` header declaring more nodes than its blocks hold
    (meshio would then read uninitialised memory as tags and coordinates)."""


def dense_enough(max_tag: float, n_nodes: int) -> bool:
    """Whether meshio's dense tag array (``max_tag + 1`` entries) is affordable for n nodes.

    >>> dense_enough(3, 3), dense_enough(2**31 - 1, 3)
    (True, False)
    """
    return max_tag <= 2 * n_nodes + SLACK


class _Malformed(Exception):
    """The bytes do not parse the way meshio would read them: meshio's error, not ours."""


def _end_line(buf, name: bytes, pos: int) -> tuple[int, int] | None:
    """Start and end of the next line from ``pos`` whose stripped text is ``$End<name>``
    (meshio's _fast_forward_to_end_block), or None."""
    key = b"$End" + name
    while True:
        i = buf.find(key, pos)
        if i < 0:
            return None
        start = buf.rfind(b"\n", 0, i) + 1
        end = buf.find(b"\n", i)
        end = len(buf) if end < 0 else end + 1
        if start >= pos and buf[start:end].strip() == key:
            return start, end
        pos = end  # no other match on this line either: linear in the file


def _line(buf, pos: int) -> tuple[bytes, int]:
    end = buf.find(b"\n", pos)
    end = len(buf) if end < 0 else end + 1
    return bytes(buf[pos:end]), end


def _sections(buf) -> tuple[str, bool, int, list[tuple[bytes, int, int, int]]]:
    """The format (version, binary, size_t bytes) and the sections meshio would visit:
    (name, body start, body end, start of the section's ``$Name`` line)."""
    pos = 0
    line, pos = _line(buf, pos)
    while line.strip() == b"$Comments":
        m = _end_line(buf, b"Comments", pos)
        if m is None:
            raise _Malformed()
        line, pos = _line(buf, m[1])
    if line.strip() != b"$MeshFormat":
        raise _Malformed()
    line, pos = _line(buf, pos)
    words = line.split()
    if len(words) < 3 or words[1] not in (b"0", b"1"):
        raise _Malformed()
    text = words[0].decode("ascii", "replace")
    version = _VERSIONS.get(text) or _MAJOR.get(text.split(".")[0])
    if version is None:
        raise _Malformed()
    binary = words[1] == b"1"
    try:
        size_t = int(words[2])
    except ValueError:
        raise _Malformed() from None
    m = _end_line(buf, b"MeshFormat", pos)
    if m is None:
        raise _Malformed()
    pos = m[1]
    sections = []
    while pos < len(buf):
        start = pos
        line, pos = _line(buf, pos)
        name = line.strip()
        if not name:
            continue
        if not name.startswith(b"$"):
            break  # meshio stops here with an error
        name = name[1:]
        m = _end_line(buf, name, pos)
        end = len(buf) if m is None else m[0]
        sections.append((name, pos, end, start))
        pos = len(buf) if m is None else m[1]
    return version, binary, size_t, sections


def _numbers(body) -> np.ndarray:
    """Every leading number of an ASCII section, as meshio's ``np.fromfile(sep=" ")`` sees them."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        try:
            return np.fromstring(bytes(body), dtype=np.float64, sep=" ")
        except ValueError:  # a numpy that raises on unmatched data instead of warning
            raise _Malformed() from None


def _ascii_tags(version: str, body) -> tuple[np.ndarray, int]:
    """Node tags (float64) and node count of an ASCII ``$Nodes`` body."""
    if version == "2.2":
        first, rest = _line(body, 0)
        try:
            n = int(first)
        except ValueError:
            raise _Malformed() from None
        values = _numbers(body[rest:])
        if n < 0 or len(values) < 4 * n:
            raise _Malformed()
        return values[: 4 * n : 4], n
    values = _numbers(body)
    head = 4 if version == "4.1" else 2
    if len(values) < head:
        raise _Malformed()
    blocks, total = values[0], values[1]
    i, tags = head, []
    for _ in range(int(min(blocks, len(values)))):
        if i + 4 > len(values):
            raise _Malformed()
        parametric, n = values[i + 2], int(values[i + 3])
        if parametric != 0 or n < 0:
            raise _Malformed()  # meshio does not read parametric nodes
        i += 4
        if version == "4.1":  # n tags, then n coordinate triples
            tags.append(values[i : i + n])
        else:  # 4.0: n lines "tag x y z"
            tags.append(values[i : i + 4 * n : 4])
        i += 4 * n
        if i > len(values):
            raise _Malformed()
    if int(min(blocks, len(values))) != blocks:
        raise _Malformed()
    return (np.concatenate(tags) if tags else np.zeros(0)), int(total)


def _binary_tags(version: str, size_t: int, buf, start: int, end: int) -> tuple[np.ndarray, int]:
    """Node tags and node count of a binary Gmsh 4.x ``$Nodes`` body (meshio's layout)."""
    if size_t not in (1, 2, 4, 8):
        raise _Malformed()
    st = np.dtype(f"u{size_t}")
    ulong = np.dtype("L")
    pos, tags = start, []

    def take(dtype, count):
        nonlocal pos
        nbytes = np.dtype(dtype).itemsize * count
        if count < 0 or pos + nbytes > end:
            raise _Malformed()
        out = np.frombuffer(buf, dtype=dtype, count=count, offset=pos)
        pos += nbytes
        return out

    if version == "4.1":
        blocks, total = (int(v) for v in take(st, 4)[:2])
        for _ in range(blocks):
            _, _, parametric = take(np.int32, 3)
            n = int(take(st, 1)[0])
            if parametric != 0:
                raise _Malformed()
            tags.append(take(st, n).astype(np.float64))
            take(np.float64, 3 * n)
    else:
        blocks, total = (int(v) for v in take(ulong, 2))
        for _ in range(blocks):
            take(np.int32, 3)
            n = int(take(ulong, 1)[0])
            tags.append(take(np.dtype([("tag", np.int32), ("x", np.float64, (3,))]), n)["tag"].astype(np.float64))
    return (np.concatenate(tags) if tags else np.zeros(0)), total


# ---------------------------------------------------------------------------
# Renumbering an ASCII file


def _renumber(tags: list[int]) -> tuple[dict[int, int], int]:
    unique = sorted(set(tags))
    if unique and unique[0] < 1:  # meshio would index from the end: not a file to repair silently
        raise GmshRefused("tags below 1 too")
    return {t: k + 1 for k, t in enumerate(unique)}, len(unique)


def _exact_ints(tokens: list[bytes]) -> list[int]:
    try:
        values = [int(t) for t in tokens]
    except ValueError:
        raise GmshRefused("tags or references that are not integers") from None
    return values


def _cell_nodes(gmsh_type: int) -> int | None:
    from meshio._common import num_nodes_per_cell
    from meshio.gmsh.common import _gmsh_to_meshio_type

    kind = _gmsh_to_meshio_type.get(gmsh_type)
    return None if kind is None else num_nodes_per_cell.get(kind)


def _rewrite_22(nodes: bytes, elements: bytes) -> tuple[bytes, bytes]:
    first, rest = _line(nodes, 0)
    n = int(first)
    tokens = nodes[rest:].split()
    tags = _exact_ints(tokens[: 4 * n : 4])
    new, unique = _renumber(tags)
    missing = unique + 1  # a reference to no node: beyond the renumbered tags, so meshio still fails on it
    out = [first.rstrip(b"\r\n") + b"\n"]
    for k in range(n):
        x, y, z = tokens[4 * k + 1 : 4 * k + 4]
        out.append(b"%d %s %s %s\n" % (new[tags[k]], x, y, z))
    new_nodes = b"".join(out)

    first, pos = _line(elements, 0)
    count = int(first)
    out = [first.rstrip(b"\r\n") + b"\n"]
    for _ in range(count):
        line, pos = _line(elements, pos)
        words = line.split()
        if not words:
            raise ValueError("fewer elements than declared")  # meshio fails here too
        width = _cell_nodes(int(words[1])) if len(words) > 3 else None
        if width is None or len(words) < 3 + width:
            out.append(line)  # meshio's error, unchanged
            continue
        refs = [b"%d" % new.get(t, missing) for t in _exact_ints(words[len(words) - width :])]
        out.append(b" ".join(words[: len(words) - width] + refs) + b"\n")
    out.append(elements[pos:])
    return new_nodes, b"".join(out)


def _rewrite_41(nodes: bytes, elements: bytes) -> tuple[bytes, bytes]:
    tokens = nodes.split()
    blocks = int(tokens[0])
    i, layout, tags = 4, [], []
    for _ in range(blocks):
        head = tokens[i : i + 4]
        n = int(head[3])
        if n < 0:
            raise ValueError("negative node count")
        tags.extend(_exact_ints(tokens[i + 4 : i + 4 + n]))
        layout.append((head, i + 4 + n, n))
        i += 4 + 4 * n
    new, unique = _renumber(tags)
    missing = unique + 1
    out = [b"%s %s 1 %d\n" % (tokens[0], tokens[1], unique)]
    t = 0
    for head, coords, n in layout:
        out.append(b" ".join(head) + b"\n")
        out.extend(b"%d\n" % new[tags[t + k]] for k in range(n))
        out.extend(b" ".join(tokens[coords + 3 * k : coords + 3 * k + 3]) + b"\n" for k in range(n))
        t += n
    new_nodes = b"".join(out)

    tokens = elements.split()
    blocks = int(tokens[0])
    out = [b" ".join(tokens[:4]) + b"\n"]
    i = 4
    for _ in range(blocks):
        head = tokens[i : i + 4]
        k, n = _cell_nodes(int(head[2])), int(head[3])
        if k is None or len(head) < 4:
            raise GmshRefused("an element type meshio does not read")
        out.append(b" ".join(head) + b"\n")
        i += 4
        for _ in range(n):
            row = tokens[i : i + 1 + k]
            refs = [b"%d" % new.get(v, missing) for v in _exact_ints(row[1:])]
            out.append(b" ".join([row[0]] + refs) + b"\n")
            i += 1 + k
    out.extend(w + b"\n" for w in tokens[i:])
    return new_nodes, b"".join(out)


@contextlib.contextmanager
def readable(path: str | os.PathLike[str]) -> Iterator[Path]:
    """The file to give meshio's Gmsh reader for ``path``: itself, or a renumbered copy.

    Parameters
    ----------
    path : str or path-like
        A file meshio will read as Gmsh (whatever its content).

    Yields
    ------
    Path
        ``path`` itself unless its node tags are sparse; then a temporary ASCII
        copy with the tags renumbered, removed when the context exits.

    Raises
    ------
    GmshRefused
        For sparse node tags in a file that is not renumbered (see the module
        docstring); a one-line message.
    """
    p = Path(os.fspath(path))
    with open(p, "rb") as f:
        try:
            buf = mmap.mmap(f.fileno(), 0, access=mmap.ACCESS_READ)
        except (ValueError, OSError):  # empty, or not mappable: nothing meshio could blow up on
            yield p
            return
    try:
        copy = _sparse_copy(buf)
    finally:
        with contextlib.suppress(BufferError):  # a numpy view still alive: the map goes with it
            buf.close()
    if copy is None:
        yield p
        return
    import tempfile  # here, not at the top: reading a mesh needs it only for this copy

    fd, name = tempfile.mkstemp(suffix=".msh", prefix="delcheck-gmsh-")
    try:
        with os.fdopen(fd, "wb") as out:
            out.write(copy)
        del copy
        yield Path(name)
    finally:
        with contextlib.suppress(OSError):
            os.unlink(name)


def _sparse_copy(buf) -> bytes | None:
    """The renumbered file, or None when meshio can read ``buf`` as it is."""
    try:
        version, binary, size_t, sections = _sections(buf)
    except _Malformed:
        return None
    names = [s[0] for s in sections]
    if b"Elements" not in names:
        return None  # meshio inverts the tags only to read elements
    first_elements = names.index(b"Elements")
    worst = None
    for name, start, end, _ in sections:
        if name != b"Nodes":
            continue
        if version == "2.2" and binary:
            continue  # meshio requires the tags 1..n in binary Gmsh 2.2
        try:
            tags, n = _binary_tags(version, size_t, buf, start, end) if binary else _ascii_tags(version, buf[start:end])
        except _Malformed:
            break  # meshio stops at this section
        if n > len(tags) and not (version == "4.0" and binary):
            # meshio's node arrays are np.empty(n): the rows no block fills are garbage
            raise GmshRefused(f"Gmsh {version} $Nodes section declares {n} nodes, its blocks hold {len(tags)}")
        largest = float(tags.max()) if len(tags) else 0.0
        if not dense_enough(largest, len(tags)):  # the tags read, not a header count
            worst = (largest, len(tags))
            break
    if worst is None:
        return None
    largest, n = worst
    what = (
        f"Gmsh {version} {'binary' if binary else 'ASCII'} file with sparse node tags "
        f"(largest {largest:.0f} for {n} nodes)"
    )
    if binary or version == "4.0":
        raise GmshRefused(
            f"{what}: not supported, only ASCII Gmsh 2.2 and 4.1 are renumbered "
            "(renumber the nodes 1..n, or save the mesh as ASCII)"
        )
    if names.count(b"Nodes") != 1 or names.count(b"Elements") != 1 or names.index(b"Nodes") > first_elements:
        raise GmshRefused(f"{what}: not supported with several $Nodes or $Elements sections")
    ((_, n0, n1, _),) = [s for s in sections if s[0] == b"Nodes"]
    ((_, e0, e1, _),) = [s for s in sections if s[0] == b"Elements"]
    rewrite = _rewrite_22 if version == "2.2" else _rewrite_41
    try:
        nodes, elements = rewrite(bytes(buf[n0:n1]), bytes(buf[e0:e1]))
    except GmshRefused as exc:
        raise GmshRefused(f"{what}: {exc}") from None
    except (ValueError, IndexError):
        raise GmshRefused(f"{what}: malformed $Nodes or $Elements section") from None
    return b"".join([buf[:n0], nodes, buf[n1:e0], elements, buf[e1:]])


# ---------------------------------------------------------------------------
# Writing: what meshio's Gmsh 4.1 writer needs to write a file its reader reads back

_DIM_TAGS, _PHYSICAL, _GEOMETRICAL = "gmsh:dim_tags", "gmsh:physical", "gmsh:geometrical"


def _most_common(values: np.ndarray) -> int:
    """The most common non-negative value (the smallest on a tie), else 0."""
    good = values[values >= 0]
    if not len(good):
        return 0
    unique, counts = np.unique(good, return_counts=True)
    return int(unique[np.argmax(counts)])


def writable_tags(file_format: str, point_data: dict, triangle_data: dict) -> tuple[dict, dict]:
    """Point and triangle data that meshio's Gmsh 4.1 writer turns into a readable file.

    meshio writes one element block for the triangles, whose entity is the
    first triangle's ``gmsh:geometrical`` tag, and an ``$Entities`` section
    from the nodes' ``gmsh:dim_tags`` that takes the block's physical tag
    from ``gmsh:physical``. It fails without ``gmsh:physical`` (KeyError), and
    writes a file its reader cannot read when the block's entity is not among
    the nodes' entities (KeyError on reading). So here

    * ``gmsh:geometrical`` and ``gmsh:physical`` become uniform, the most
      common non-negative value (one block has one entity anyway);
    * ``gmsh:dim_tags`` is kept only if both tags are there and some node
      lies on the triangles' entity (dimension 2); otherwise it is dropped,
      and the file has no ``$Entities`` (physical tags then are not written).

    Gmsh 2.2 (``"gmsh22"``) stores both tags per element and needs nothing.

    Parameters
    ----------
    file_format : str
        The meshio writer name.
    point_data, triangle_data : dict of str to ndarray

    Returns
    -------
    point_data, triangle_data : dict
        New dicts (the inputs are not modified).

    Examples
    --------
    >>> p, t = writable_tags("gmsh", {"gmsh:dim_tags": np.array([[2, 0], [2, 0], [2, 0]])},
    ...                      {"gmsh:geometrical": np.array([1, -1])})
    >>> sorted(p), t["gmsh:geometrical"].tolist()
    ([], [1, 1])
    """
    pdata, tdata = dict(point_data), dict(triangle_data)
    if file_format != "gmsh":
        return pdata, tdata
    tags = {}
    for key in (_GEOMETRICAL, _PHYSICAL):
        values = tdata.get(key)
        if values is None:
            continue
        values = np.asarray(values)
        if values.ndim != 1 or values.dtype.kind not in "iu" or not len(values):
            del tdata[key]  # nothing meshio could write as a tag
            continue
        tags[key] = _most_common(values)
        tdata[key] = np.full(len(values), tags[key], dtype=values.dtype)
    dim_tags = pdata.get(_DIM_TAGS)
    if dim_tags is not None:
        d = np.asarray(dim_tags)
        keep = (
            len(tags) == 2
            and d.ndim == 2
            and d.shape[1] == 2
            and d.dtype.kind in "iu"
            and len(d)
            and bool(((d[:, 0] >= 0) & (d[:, 0] <= 3)).all())
            and bool(((d[:, 0] == 2) & (d[:, 1] == tags[_GEOMETRICAL])).any())
        )
        if not keep:
            del pdata[_DIM_TAGS]
    return pdata, tdata
