"""Fuzzing the readers: no input may crash, hang or blow up ``delcheck verify``.

Every first-class reader (OBJ, OFF, ASCII PLY, binary PLY in both byte orders,
Triangle's ``.ele`` with its ``.node`` and ``.poly``: one of the three mutated)
and the meshio fallback (legacy VTK, VTU, Gmsh 2.2 and 4.1 ``.msh`` in ASCII and
binary, Medit, STL) gets

* random bytes under each extension,
* plausible headers (random counts, types, keywords) followed by random bytes,
* mutations of real files (``examples/``, ``tests/fixtures/formats/`` and
  meshes generated here in every format): bit flips, byte changes,
  truncations, insertions and deletions of bytes, duplicated, deleted,
  swapped and garbled lines, numbers replaced by absurd ones
  (``999999999999``, ``-1``, ``2**63``, ``nan``, ...), repeated regions,

and for every input:

* ``read_mesh(FILE)`` returns a MeshData or raises
  :class:`~delcheck.errors.ReadError` with a one-line message, nothing else;
* ``delcheck verify FILE`` (in-process, click's CliRunner on
  :func:`delcheck.cli.main`) exits 2 or 3 with exactly one stderr line
  ``delcheck: FILE: ...``, or 0 or 1 with an empty stderr (an input that
  happens to be a valid mesh), never 4, never a traceback; with
  ``--format json`` stdout is exactly one JSON object carrying the same
  exit code;
* each of the two takes less than :data:`TIME_LIMIT` seconds of CPU (a slow
  run is repeated twice before it counts), and a wall-clock guard aborts an
  input after :data:`HANG_LIMIT` seconds (a hang);
* memory stays bounded: the campaign runs under ``RLIMIT_AS`` = current
  address space + 1 GB (Linux); an input whose allocation is refused under
  it is replayed in a fresh process *without* the limit, watched, and killed
  at 1 GB of resident memory (a blow-up, unless the request was refused or
  never touched: an absurd header count); the growth of the peak resident
  set over the whole campaign is checked too; and the absurd-count files
  run in a subprocess limited to 2 GB of address space.

Every input also goes through the differential check of the fast readers: when
a fast reader accepts a file, meshio's reader must give the same MeshData (or
fail too).

Half of the mutated inputs run with the compiled paths forced on (the fast
check, the compiled PLY face walk, the compiled exact predicates), and each
draws a verify option (``--constrained``, ``--merge-duplicates``,
``--tolerance``, ``--method paper``). Valid meshes at extreme scales are also
checked against the exact oracle through the CLI.

CI runs about 1,740 inputs (about 10 s of CPU). The long campaign::

    DELCHECK_FUZZ_EXAMPLES=20000 python -m pytest tests/test_fuzz_readers.py -p no:cacheprovider

sets the number of examples of *each* hypothesis test (``docs/robustness.md``
says what it found). ``DELCHECK_FUZZ_SEED`` fixes hypothesis' seed.
Minimal reproducers of fixed findings live in ``tests/fixtures/fuzz/`` and are
replayed by :func:`test_fixture_reproducers`; those of open findings are in
``tests/fixtures/fuzz/open/`` (see its README and :data:`KNOWN_OPEN`).
"""

from __future__ import annotations

import contextlib
import importlib.util
import json
import os
import re
import resource
import signal
import struct
import subprocess
import sys
import textwrap
import time
from pathlib import Path
from unittest import mock

import meshgen
import meshio
import numpy as np
import pytest
from click.testing import CliRunner
from hypothesis import HealthCheck, given, seed, settings
from hypothesis import strategies as st

from delcheck import engine, formats
from delcheck.cli import main
from delcheck.errors import ReadError
from delcheck.io import read_mesh, write_mesh
from delcheck.meshdata import MeshData

ROOT = Path(__file__).resolve().parent.parent
FIXTURES = Path(__file__).resolve().parent / "fixtures"
REPRODUCERS = FIXTURES / "fuzz"

#: Seconds one read or one ``delcheck verify`` may take.
TIME_LIMIT = 2.0
#: Seconds after which an input counts as a hang and is aborted.
HANG_LIMIT = 20.0
LONG = int(os.environ.get("DELCHECK_FUZZ_EXAMPLES", "0"))

#: Peak resident set growth allowed over a whole campaign, and the address space granted above the
#: campaign's start (bytes). Long campaigns get 32 KB more per example: click's CliRunner and
#: hypothesis keep about 10 KB per input (measured: 771 MB over 160,000 inputs), delcheck nothing.
RSS_GROWTH_LIMIT = (1 << 30) + LONG * (32 << 10)
ADDRESS_SPACE_HEADROOM = (1 << 30) + LONG * (32 << 10)

#: An allocation refused under the campaign's address-space limit: the input asked for gigabytes.
ALLOCATION_FAILURE = re.compile(r"Unable to allocate|MemoryError|cannot allocate|out of memory", re.I)
#: A refused allocation is replayed in a fresh process without the limit, killed at this RSS.
REPLAY_RSS_KILL = 1 << 30
REPLAY_SECONDS = 20.0

#: Open findings (docs/robustness.md, tests/fixtures/fuzz/open/): inputs that hit one are counted in
#: COUNTS["known:<name>"] instead of failing, until it is fixed. None is open now: the last one,
#: "gmsh-dense-node-tags" (meshio's dense array of max(node tag) + 1 entries), is handled by
#: delcheck.formats.gmsh, and a blow-up on any input fails the campaign again.
KNOWN_OPEN: dict = {}

_REPLAYED: dict[bytes, tuple[bool, int, float]] = {}
_REPLAY_SCRIPT = textwrap.dedent("""
    import sys
    from click.testing import CliRunner
    from delcheck.cli import main
    CliRunner().invoke(main, ["verify", sys.argv[1]])
""")


def _vm_rss(pid: int) -> int:
    try:
        with open(f"/proc/{pid}/status") as f:
            for line in f:
                if line.startswith("VmRSS:"):
                    return int(line.split()[1]) * 1024
    except OSError:
        pass
    return 0


def replay_without_limit(path: Path) -> tuple[bool, int, float] | None:
    """``delcheck verify FILE`` in a fresh process without the address-space limit, watched:
    (killed for passing REPLAY_RSS_KILL or REPLAY_SECONDS, peak RSS, seconds). None off Linux."""
    if not Path("/proc/self/status").exists():
        return None
    key = path.read_bytes() + path.suffix.encode()
    if key in _REPLAYED:
        return _REPLAYED[key]
    saved = resource.getrlimit(resource.RLIMIT_AS)
    resource.setrlimit(resource.RLIMIT_AS, (saved[1], saved[1]))  # the child starts without the limit
    try:
        proc = subprocess.Popen(
            [sys.executable, "-c", _REPLAY_SCRIPT, str(path)],
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
            cwd=ROOT,
        )
    finally:
        resource.setrlimit(resource.RLIMIT_AS, saved)
    t0, peak, killed = time.perf_counter(), 0, False
    try:
        while proc.poll() is None:
            peak = max(peak, _vm_rss(proc.pid))
            if peak > REPLAY_RSS_KILL or time.perf_counter() - t0 > REPLAY_SECONDS:
                killed = True
                break
            time.sleep(0.01)
    finally:
        if proc.poll() is None:
            proc.kill()
        proc.wait()
    _REPLAYED[key] = (killed, peak, time.perf_counter() - t0)
    return _REPLAYED[key]


def _allocation_failure(path: Path, message: str) -> None:
    """A refused huge allocation is harmless when, without the limit, the request is refused or never
    touched (a header count far beyond the file): the replay stays small and quick. Otherwise it is a
    memory blow-up, and fails unless it is a known open finding."""
    if not ALLOCATION_FAILURE.search(message):
        return
    COUNTS["allocation_refused"] = COUNTS.get("allocation_refused", 0) + 1
    verdict = replay_without_limit(path)
    if verdict is None or not verdict[0]:
        return
    for name, matches in KNOWN_OPEN.items():
        if matches(path, message):
            COUNTS[f"known:{name}"] = COUNTS.get(f"known:{name}", 0) + 1
            return
    killed, peak, seconds = verdict
    raise AssertionError(
        f"memory blow-up: without the limit, verify was killed at {peak >> 20} MB RSS "
        f"after {seconds:.1f} s; with it: {message}"
    )


def examples(default: int) -> int:
    """CI example count, or the long campaign's."""
    return LONG or default


_SEED = os.environ.get("DELCHECK_FUZZ_SEED")


def fuzz_settings(default: int):
    """Hypothesis settings of one fuzz test: its example count, no deadline (timed here instead)."""
    return settings(max_examples=examples(default), deadline=None, suppress_health_check=list(HealthCheck))


def _maybe_seed(f):
    return seed(int(_SEED))(f) if _SEED else f


# Inputs checked per test and exit code, refused allocations, known findings, the peak RSS growth:
# for docs/robustness.md, written as JSON to $DELCHECK_FUZZ_COUNTS at the end of the module.
COUNTS: dict[str, int] = {}


# ---------------------------------------------------------------------------
# Seed files


def _ply_binary(points, tris, endian: str, *, extra_point_prop=False, count_type="uchar", index_type="int"):
    """A binary PLY written by hand, in either byte order."""
    order = "<" if endian == "little" else ">"
    n, m = len(points), len(tris)
    head = [
        "ply",
        f"format binary_{endian}_endian 1.0",
        "comment fuzz seed",
        f"element vertex {n}",
        "property double x",
        "property double y",
        "property double z",
    ]
    vdt = [("x", order + "f8"), ("y", order + "f8"), ("z", order + "f8")]
    if extra_point_prop:
        head.append("property float quality")
        vdt.append(("quality", order + "f4"))
    head += [f"element face {m}", f"property list {count_type} {index_type} vertex_indices", "end_header"]
    verts = np.zeros(n, dtype=vdt)
    verts["x"], verts["y"] = points[:, 0], points[:, 1]
    verts["z"] = points[:, 2] if points.shape[1] > 2 else 0.0
    if extra_point_prop:
        verts["quality"] = np.arange(n)
    cdt = {"uchar": "u1", "uint8": "u1", "ushort": "u2", "int": "i4", "uint": "u4"}
    fdt = np.dtype([("k", order + cdt[count_type]), ("v", order + cdt[index_type], (3,))])
    faces = np.zeros(m, dtype=fdt)
    faces["k"] = 3
    faces["v"] = tris
    return ("\n".join(head) + "\n").encode() + verts.tobytes() + faces.tobytes()


def _ply_mixed(points, endian: str) -> bytes:
    """A binary PLY whose face list mixes sizes 1 to 5 (the sequential walk)."""
    order = "<" if endian == "little" else ">"
    head = (
        f"ply\nformat binary_{endian}_endian 1.0\nelement vertex {len(points)}\nproperty double x\n"
        "property double y\nproperty double z\nelement face 7\nproperty list uchar int vertex_indices\n"
        "end_header\n"
    ).encode()
    body = np.asarray(points, dtype=order + "f8").tobytes()
    for face in ([0, 1, 2], [0, 1, 2, 3], [3, 4, 5], [1, 2], [0], [0, 1, 2, 3, 4], [2, 3, 4]):
        body += struct.pack(order + "B" + "i" * len(face), len(face), *face)
    return head + body


def _meshio_bytes(tmp: Path, name: str, points, tris, fmt, lines=None, **kw) -> bytes:
    path = tmp / name
    cells = [("triangle", np.asarray(tris, dtype=np.int32 if fmt == "ply" else np.int64))]
    if lines is not None:
        cells.append(("line", np.asarray(lines, dtype=cells[0][1].dtype)))
    cell_data = {}
    if fmt in ("gmsh", "gmsh22"):
        cell_data = {
            "gmsh:physical": [np.ones(len(c[1]), dtype=np.int32) for c in cells],
            "gmsh:geometrical": [np.ones(len(c[1]), dtype=np.int32) for c in cells],
        }
    mesh = meshio.Mesh(points, cells, cell_data=cell_data)
    with warnings_off():
        meshio.write(path, mesh, file_format=fmt, **kw)
    return path.read_bytes()


@contextlib.contextmanager
def warnings_off():
    import io as _io
    import warnings

    with (
        warnings.catch_warnings(),
        contextlib.redirect_stdout(_io.StringIO()),
        contextlib.redirect_stderr(_io.StringIO()),
    ):
        warnings.simplefilter("ignore")
        yield


def _generated_seeds(tmp: Path) -> dict[str, bytes]:
    pts2, tris = meshgen.random_delaunay(9, seed=5)
    tris = meshgen.perturbed(pts2, tris, 2, seed=5)
    pts3 = np.column_stack([pts2, np.zeros(len(pts2))])
    terrain = np.column_stack([pts2, np.sin(pts2[:, 0])])
    lines = np.array([[0, 1], [1, 2]])
    seeds = {}
    seeds["gen.obj"] = _meshio_bytes(tmp, "a.obj", pts3, tris, "obj")
    seeds["gen2d.obj"] = (
        "".join(f"v {x!r} {y!r}\n" for x, y in pts2.tolist())
        + "g one\n"
        + "".join(f"f {a + 1}/1 {b + 1}/2 {c + 1}/3\n" for a, b, c in tris[:-1])
        + "g two\nf 1 2 3 4\n"
        + f"f {' '.join(map(str, tris[-1] - len(pts2)))}\n"
    ).encode()
    seeds["gen.off"] = _meshio_bytes(tmp, "a.off", pts3, tris, "off")
    seeds["gen_ascii.ply"] = _meshio_bytes(tmp, "a.ply", terrain, tris, "ply", binary=False)
    seeds["gen_le.ply"] = _meshio_bytes(tmp, "b.ply", pts3, tris, "ply", binary=True)
    seeds["gen_lines_le.ply"] = _meshio_bytes(tmp, "c.ply", pts3, tris, "ply", lines=lines, binary=True)
    seeds["gen_be.ply"] = _ply_binary(pts3, tris, "big", extra_point_prop=True)
    seeds["gen_be_uint.ply"] = _ply_binary(pts3, tris, "big", count_type="uint8", index_type="uint")
    seeds["gen_le_hand.ply"] = _ply_binary(terrain, tris, "little", extra_point_prop=True)
    seeds["gen_mixed_le.ply"] = _ply_mixed(pts3, "little")
    seeds["gen_mixed_be.ply"] = _ply_mixed(pts3, "big")
    seeds["gen_ascii.vtk"] = _meshio_bytes(tmp, "a.vtk", pts3, tris, "vtk", binary=False)
    seeds["gen_binary.vtk"] = _meshio_bytes(tmp, "b.vtk", pts3, tris, "vtk", binary=True)
    seeds["gen_ascii.vtu"] = _meshio_bytes(tmp, "a.vtu", pts3, tris, "vtu", binary=False)
    seeds["gen_binary.vtu"] = _meshio_bytes(tmp, "b.vtu", pts3, tris, "vtu", binary=True)
    seeds["gen22_ascii.msh"] = _meshio_bytes(tmp, "a.msh", pts3, tris, "gmsh22", binary=False)
    seeds["gen22_binary.msh"] = _meshio_bytes(tmp, "b.msh", pts3, tris, "gmsh22", binary=True)
    seeds["gen41_ascii.msh"] = _meshio_bytes(tmp, "c.msh", pts3, tris, "gmsh", binary=False)
    seeds["gen41_binary.msh"] = _meshio_bytes(tmp, "d.msh", pts3, tris, "gmsh", binary=True)
    seeds["gen.mesh"] = _meshio_bytes(tmp, "a.mesh", pts3, tris, "medit")
    seeds["gen_ascii.stl"] = _meshio_bytes(tmp, "a.stl", pts3, tris, "stl", binary=False)
    seeds["gen_binary.stl"] = _meshio_bytes(tmp, "b.stl", pts3, tris, "stl", binary=True)
    return seeds


def _file_seeds() -> dict[str, bytes]:
    seeds = {}
    for path in sorted((ROOT / "examples").glob("*.*")) + sorted((FIXTURES / "formats").glob("*.*")):
        if path.suffix in (".obj", ".off", ".ply"):
            seeds[f"file_{path.name}"] = path.read_bytes()
    return seeds


def _build_seeds() -> dict[str, bytes]:
    import tempfile

    with tempfile.TemporaryDirectory() as d:
        seeds = _generated_seeds(Path(d))
    seeds.update(_file_seeds())
    return seeds


SEEDS = _build_seeds()
SEED_NAMES = sorted(SEEDS)
EXTENSIONS = [".obj", ".off", ".ply", ".vtk", ".vtu", ".msh", ".mesh", ".stl"]


def _ext(name: str) -> str:
    return "." + name.rsplit(".", 1)[1]


# ---------------------------------------------------------------------------
# The contract


class Hang(BaseException):
    """An input took longer than HANG_LIMIT (BaseException: nothing in delcheck may swallow it)."""


@contextlib.contextmanager
def hang_guard(limit: float = HANG_LIMIT):
    if not hasattr(signal, "SIGALRM"):
        yield
        return

    def fire(signum, frame):
        raise Hang(f"no result after {limit} s")

    old = signal.signal(signal.SIGALRM, fire)
    signal.setitimer(signal.ITIMER_REAL, limit)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, old)


def _clock() -> tuple[float, float]:
    return time.perf_counter(), time.process_time()


def _slow(start: tuple[float, float], what: str) -> None:
    """The time bound is on CPU time (a loaded CI machine stretches wall time, not CPU time);
    blocking without CPU is the wall-clock hang guard's business."""
    cpu = time.process_time() - start[1]
    if cpu >= TIME_LIMIT:
        raise SlowRun(f"{what} took {cpu:.2f} s of CPU ({time.perf_counter() - start[0]:.2f} s wall)")


def check_read(path: Path) -> MeshData | None:
    """read_mesh gives a MeshData or a one-line ReadError, in time."""
    start = _clock()
    message = None
    with hang_guard():
        try:
            data = read_mesh(path)
        except ReadError as exc:
            message = str(exc)
            data = None
    _slow(start, "read_mesh")
    if message is not None:
        assert message and "\n" not in message, repr(message)
        _allocation_failure(path, message)
    if data is not None:
        assert isinstance(data, MeshData)
        assert data.points.dtype == np.float64 and data.points.ndim == 2 and data.points.shape[1] in (2, 3)
        assert data.triangles.dtype == np.int64 and data.triangles.shape[1:] == (3,)
        assert data.lines.dtype == np.int64 and data.lines.shape[1:] == (2,)
    return data


#: ``delcheck verify`` options the campaign draws from (``--method paper`` in text mode too: its
#: report of a flagged boundary edge once crashed, fixed finding ``paper-text-boundary-edge``).
VERIFY_OPTIONS = [(), ("--constrained",), ("--merge-duplicates",), ("--tolerance", "0.5"), ("--method", "paper")]


def run_verify(path: Path, json_output: bool, options=()) -> tuple[int, str, str]:
    """``delcheck verify [options] FILE`` in-process; checks the exit-code and stderr contract."""
    args = ["verify", *options] + (["--format", "json"] if json_output else []) + [str(path)]
    start = _clock()
    with hang_guard():
        result = CliRunner().invoke(main, args)
    out, err = result.stdout, result.stderr
    assert result.exception is None or isinstance(result.exception, SystemExit), (
        f"exception escaped: {result.exception!r}"
    )
    code = result.exit_code
    assert "Traceback" not in err and "Traceback" not in out
    assert code in (0, 1, 2, 3), f"exit {code}: {err!r}"
    if code in (2, 3):
        assert err.count("\n") == 1 and err.endswith("\n"), repr(err)
        assert err.startswith(f"delcheck: {path}: "), repr(err)
        _allocation_failure(path, err)
    else:
        assert err == "", repr(err)
    if json_output:
        lines = out.splitlines()
        assert len(lines) == 1, out
        doc = json.loads(lines[0])
        assert doc["exit_code"] == code and doc["file"] == str(path)
        assert ("error" in doc) == (code == 2)
    _slow(start, "verify")
    return code, out, err


def check_cli(path: Path, json_output: bool, options=()) -> int:
    before = path.read_bytes()
    code, _, _ = run_verify(path, json_output, options)
    assert path.read_bytes() == before
    return code


@contextlib.contextmanager
def meshio_only():
    with mock.patch.object(formats, "read", return_value=None):
        yield


def check_differential(path: Path, data: MeshData | None) -> None:
    """Where a fast reader accepts a file, meshio's path gives the same MeshData or fails too."""
    ext = path.suffix.lower()
    fmt = {".obj": "obj", ".off": "off", ".ply": "ply"}.get(ext)
    if fmt is None or data is None:
        return
    with hang_guard():
        try:
            fast = formats.read(path, fmt)
        except ReadError:
            return
    if fast is None:
        return
    with hang_guard(), meshio_only():
        try:
            ref = read_mesh(path)
        except ReadError:
            return  # meshio fails where the fast reader succeeds: allowed (the fast reader is stricter nowhere else)
    for name in ("points", "triangles", "lines"):
        a, b = getattr(fast, name), getattr(ref, name)
        assert a.dtype == b.dtype and a.shape == b.shape, (name, a.dtype, a.shape, b.dtype, b.shape)
        assert a.tobytes() == b.tobytes(), name
    assert fast.ignored_cells == ref.ignored_cells
    assert list(fast.point_data) == list(ref.point_data)
    assert list(fast.triangle_data) == list(ref.triangle_data)


@contextlib.contextmanager
def compiled_paths(on: bool):
    """With ``on``, every compiled path runs however small the input: the fast check
    (see delcheck.engine), the compiled PLY face walk (from engine.COMPILED_PLY_WALK_MIN_FACES faces) and the
    compiled exact predicates (from engine.COMPILED_EXACT_MIN_ROWS undecided rows)."""
    if not on:
        yield
        return

    with (
        mock.patch.object(engine, "COMPILED_MIN_TRIANGLES", 0),
        mock.patch.object(engine, "COMPILED_PLY_WALK_MIN_FACES", 0),
        mock.patch.object(engine, "COMPILED_EXACT_MIN_ROWS", 0),
    ):
        yield


def _timed(check, *args):
    """``check(*args)``; a run slower than TIME_LIMIT is repeated twice (a loaded CI machine),
    and fails only if every run is slow."""
    for attempt in range(3):
        try:
            return check(*args)
        except SlowRun:
            if attempt == 2:
                raise


class SlowRun(AssertionError):
    pass


def check_input(
    directory: Path, name: str, content: bytes, json_output: bool, counter: str, compiled: bool = False, options=()
) -> int:
    path = directory / name
    path.write_bytes(content)
    with compiled_paths(compiled):
        data = _timed(check_read, path)
        code = _timed(check_cli, path, json_output, options)
    if data is None:
        assert code == 2, f"read_mesh refused the file but verify exited {code}"
    else:
        assert code in (0, 1, 3)
        check_differential(path, data)
    COUNTS[counter] = COUNTS.get(counter, 0) + 1
    COUNTS[f"{counter}:exit{code}"] = COUNTS.get(f"{counter}:exit{code}", 0) + 1
    return code


# ---------------------------------------------------------------------------
# Memory: an address-space limit for the campaign, and the peak RSS growth


def _address_space() -> int | None:
    try:
        with open("/proc/self/status") as f:
            for line in f:
                if line.startswith("VmSize:"):
                    return int(line.split()[1]) * 1024
    except OSError:
        return None
    return None


def _maxrss() -> int:
    rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    return rss if sys.platform == "darwin" else rss * 1024


@pytest.fixture(scope="module")
def campaign(tmp_path_factory):
    """A scratch directory; warm caches; RLIMIT_AS = now + 1 GB for the module; RSS growth checked."""
    directory = tmp_path_factory.mktemp("fuzz")
    (directory / "warm.obj").write_bytes(SEEDS["gen.obj"])
    CliRunner().invoke(main, ["verify", str(directory / "warm.obj")])
    for name in SEED_NAMES:  # import every meshio reader once, outside the limits
        (directory / ("warm" + _ext(name))).write_bytes(SEEDS[name])
        with contextlib.suppress(ReadError):
            read_mesh(directory / ("warm" + _ext(name)))
    limited = False
    old = resource.getrlimit(resource.RLIMIT_AS)
    now = _address_space()
    if now is not None and old[0] == resource.RLIM_INFINITY:
        with contextlib.suppress(ValueError, OSError):
            resource.setrlimit(resource.RLIMIT_AS, (now + ADDRESS_SPACE_HEADROOM, old[1]))
            limited = True
    rss0 = _maxrss()
    try:
        yield directory
    finally:
        if limited:
            resource.setrlimit(resource.RLIMIT_AS, old)
        growth = _maxrss() - rss0
        COUNTS["peak_rss_growth_mb"] = growth >> 20
        _dump_counts()
        assert growth < RSS_GROWTH_LIMIT, f"peak RSS grew by {growth >> 20} MB"


def _dump_counts():
    target = os.environ.get("DELCHECK_FUZZ_COUNTS")
    if target:
        Path(target).write_text(json.dumps(COUNTS, indent=1, sort_keys=True))


# ---------------------------------------------------------------------------
# Strategies

#: Tokens worth inserting: the edges of every parser.
TOKENS = [
    b"\n",
    b"\r\n",
    b"\r",
    b" ",
    b"\t",
    b"\x00",
    b"\xff",
    b"\xc3\xa9",
    b"#",
    b"-",
    b".",
    b"e",
    b"E",
    b"+",
    b"nan",
    b"inf",
    b"-inf",
    b"NaN",
    b"1e308",
    b"1e309",
    b"-1e309",
    b"4.9e-324",
    b"0x1p3",
    b"1_0",
    b"1.e5",
    b"1.5e",
    b"0",
    b"-0",
    b"-1",
    b"1",
    b"2",
    b"3",
    b"4",
    b"255",
    b"256",
    b"65536",
    b"2147483647",
    b"2147483648",
    b"4294967296",
    b"9223372036854775807",
    b"9223372036854775808",
    b"18446744073709551616",
    b"99999999999",
    b"999999999999",
    b"1" * 40,
    b"v 0 0 0\n",
    b"f 1 2 3\n",
    b"f -1 -2 -3\n",
    b"f 1/2/3 2//3 3/4\n",
    b"f 0 0 0\n",
    b"vn 0 0 1\n",
    b"vt 0 0\n",
    b"g\n",
    b"o x\n",
    b"l 1 2\n",
    b"OFF\n",
    b"COFF\n",
    b"NOFF\n",
    b"OFF 3 1 0\n",
    b"ply\n",
    b"format ascii 1.0\n",
    b"format binary_little_endian 1.0\n",
    b"format binary_big_endian 1.0\n",
    b"element vertex 99999999999\n",
    b"element face 99999999999\n",
    b"element vertex 0\n",
    b"element edge 2\n",
    b"property float x\n",
    b"property list uchar int vertex_indices\n",
    b"property list uint int vertex_indices\n",
    b"property list uchar float vertex_indices\n",
    b"property list int int vertex_index\n",
    b"property uchar red\n",
    b"property double z\n",
    b"comment c\n",
    b"obj_info o\n",
    b"end_header\n",
    b"POINTS 99999999999 double\n",
    b"CELLS 2 8\n",
    b"CELL_TYPES 1\n",
    b"POINT_DATA 3\n",
    b"DATASET UNSTRUCTURED_GRID\n",
    b"$Nodes\n",
    b"$EndNodes\n",
    b"$Elements\n",
    b"$EndElements\n",
    b"$MeshFormat\n2.2 0 8\n$EndMeshFormat\n",
    b'<Piece NumberOfPoints="99999999999" NumberOfCells="1">',
    b"<DataArray",
    b"</VTKFile>",
    b"Vertices\n",
    b"Triangles\n",
    b"End\n",
    b"facet normal 0 0 1\n",
    b"endsolid\n",
]
ABSURD_NUMBERS = [
    b"0",
    b"-1",
    b"-2",
    b"1",
    b"3",
    b"4",
    b"255",
    b"65535",
    b"2147483647",
    b"2147483648",
    b"4294967295",
    b"4294967296",
    b"9223372036854775807",
    b"9223372036854775808",
    b"99999999999",
    b"999999999999",
    b"1" * 30,
    b"1e9",
    b"1e300",
    b"nan",
    b"inf",
    b"-0",
    b"0.5",
]

_position = st.integers(0, 2**32)


@st.composite
def mutation(draw):
    kind = draw(
        st.sampled_from(
            [
                "flip",
                "byte",
                "truncate",
                "insert",
                "delete",
                "dup_line",
                "del_line",
                "swap_lines",
                "garble_line",
                "number",
                "repeat",
            ]
        )
    )
    return (
        kind,
        draw(_position),
        draw(_position),
        draw(st.one_of(st.sampled_from(TOKENS), st.binary(min_size=1, max_size=12))),
        draw(st.sampled_from(ABSURD_NUMBERS)),
    )


_NUMBER = re.compile(rb"-?\d+(?:\.\d*)?(?:[eE][-+]?\d+)?")


def _lines(data: bytes) -> list[bytes]:
    return data.splitlines(keepends=True) or [b""]


def apply_mutation(data: bytes, op) -> bytes:
    kind, p, q, token, number = op
    n = len(data)
    if kind == "flip" and n:
        i = p % n
        return data[:i] + bytes([data[i] ^ (1 << (q % 8))]) + data[i + 1 :]
    if kind == "byte" and n:
        i = p % n
        return data[:i] + token[:1] + data[i + 1 :]
    if kind == "truncate":
        return data[: p % (n + 1)]
    if kind == "insert":
        i = p % (n + 1)
        return data[:i] + token * (1 + q % 3) + data[i:]
    if kind == "delete" and n:
        i = p % n
        return data[:i] + data[i + 1 + q % 64 :]
    if kind == "repeat" and n:
        i = p % n
        chunk = data[i : i + 1 + q % 256]
        return data[:i] + chunk * (2 + q % 4) + data[i:]
    lines = _lines(data)
    k = p % len(lines)
    if kind == "dup_line":
        return b"".join(lines[: k + 1] + lines[k:])
    if kind == "del_line":
        return b"".join(lines[:k] + lines[k + 1 :])
    if kind == "swap_lines":
        j = q % len(lines)
        lines[k], lines[j] = lines[j], lines[k]
        return b"".join(lines)
    if kind == "garble_line":
        k = p % min(len(lines), 16)  # the header
        words = lines[k].split()
        if words:
            words[q % len(words)] = token.strip() or b"?"
        lines[k] = b" ".join(words) + b"\n"
        return b"".join(lines)
    if kind == "number":
        found = list(_NUMBER.finditer(data[:65536]))
        if found:
            m = found[(p % 24) if q % 2 else p % len(found)] if len(found) > 24 else found[p % len(found)]
            return data[: m.start()] + number + data[m.end() :]
    return data


@st.composite
def mutated_file(draw):
    name = draw(st.sampled_from(SEED_NAMES))
    data = SEEDS[name]
    for op in draw(st.lists(mutation(), min_size=1, max_size=4)):
        data = apply_mutation(data, op)
    ext = (
        draw(st.one_of(st.just(_ext(name)), st.sampled_from(EXTENSIONS)))
        if draw(st.integers(0, 9)) == 0
        else _ext(name)
    )
    return name, ext, data


_word = st.one_of(
    st.sampled_from([t.strip() for t in TOKENS if t.strip()] + ABSURD_NUMBERS),
    st.text("abcdefxyz0123456789.-+e_", min_size=1, max_size=8).map(str.encode),
)


@st.composite
def ply_header(draw):
    """A plausible PLY header with random elements, properties and counts, then random bytes."""
    enc = draw(st.sampled_from(["ascii", "binary_little_endian", "binary_big_endian", "binary", "ASCII"]))
    lines = [b"ply", b"format " + enc.encode() + b" " + draw(st.sampled_from([b"1.0", b"1", b"2.0", b""]))]
    types = [
        b"char",
        b"uchar",
        b"short",
        b"ushort",
        b"int",
        b"uint",
        b"float",
        b"double",
        b"int8",
        b"uint8",
        b"int16",
        b"uint16",
        b"int32",
        b"uint32",
        b"int64",
        b"float32",
        b"float64",
        b"bogus",
    ]
    for _ in range(draw(st.integers(0, 3))):
        lines.append(draw(st.sampled_from([b"comment x", b"obj_info y", b"", b"comment"])))
    for _ in range(draw(st.integers(1, 3))):
        element = draw(st.sampled_from([b"vertex", b"face", b"edge", b"material", b"vertex"]))
        count = draw(st.one_of(st.sampled_from(ABSURD_NUMBERS), st.integers(0, 12).map(lambda i: str(i).encode())))
        lines.append(b"element " + element + b" " + count)
        for _ in range(draw(st.integers(0, 5))):
            if draw(st.booleans()):
                lines.append(
                    b"property "
                    + draw(st.sampled_from(types))
                    + b" "
                    + draw(st.sampled_from([b"x", b"y", b"z", b"nx", b"red", b"x", b"quality"]))
                )
            else:
                lines.append(
                    b"property list "
                    + draw(st.sampled_from(types))
                    + b" "
                    + draw(st.sampled_from(types))
                    + b" "
                    + draw(st.sampled_from([b"vertex_indices", b"vertex_index", b"other"]))
                )
    lines.append(b"end_header")
    body = draw(
        st.one_of(
            st.binary(max_size=400),
            st.lists(st.lists(_word, min_size=1, max_size=6).map(b" ".join), max_size=20).map(b"\n".join),
        )
    )
    return b"\n".join(lines) + b"\n" + body


@st.composite
def text_file(draw):
    """Lines of OBJ / OFF / VTK / Gmsh / Medit keywords and numbers in random order."""
    ext = draw(st.sampled_from([".obj", ".off", ".vtk", ".msh", ".mesh"]))
    first = {
        ".obj": [],
        ".off": [b"OFF"],
        ".vtk": [b"# vtk DataFile Version 4.2", b"fuzz", b"ASCII", b"DATASET UNSTRUCTURED_GRID"],
        ".msh": [
            b"$MeshFormat",
            draw(st.sampled_from([b"2.2 0 8", b"4.1 0 8", b"4.1 1 8", b"2.2 1 8"])),
            b"$EndMeshFormat",
        ],
        ".mesh": [b"MeshVersionFormatted 2", b"Dimension 3"],
    }[ext]
    keywords = {
        ".obj": [b"v", b"vn", b"vt", b"f", b"g", b"o", b"l", b"#", b"s", b"usemtl"],
        ".off": [b""],
        ".vtk": [
            b"POINTS",
            b"CELLS",
            b"CELL_TYPES",
            b"POINT_DATA",
            b"CELL_DATA",
            b"SCALARS",
            b"LOOKUP_TABLE",
            b"FIELD",
        ],
        ".msh": [
            b"$Nodes",
            b"$EndNodes",
            b"$Elements",
            b"$EndElements",
            b"$Entities",
            b"$EndEntities",
            b"$PhysicalNames",
            b"",
        ],
        ".mesh": [b"Vertices", b"Triangles", b"Edges", b"End", b""],
    }[ext]
    body = draw(
        st.lists(
            st.tuples(st.sampled_from(keywords), st.lists(_word, max_size=5)).map(lambda t: b" ".join([t[0], *t[1]])),
            max_size=25,
        )
    )
    return ext, b"\n".join(first + body) + draw(st.sampled_from([b"\n", b"", b"\r\n"]))


# ---------------------------------------------------------------------------
# The campaign


@fuzz_settings(100)
@_maybe_seed
@given(ext=st.sampled_from(EXTENSIONS), content=st.binary(min_size=1, max_size=600), json_output=st.booleans())
def test_random_bytes(campaign, ext, content, json_output):
    code = check_input(campaign, "bytes" + ext, content, json_output, "random_bytes")
    assert code in (2, 3)


@fuzz_settings(500)
@_maybe_seed
@given(
    case=mutated_file(),
    json_output=st.booleans(),
    compiled=st.booleans(),
    options=st.one_of(st.just(()), st.sampled_from(VERIFY_OPTIONS)),
)
def test_mutated_files(campaign, case, json_output, compiled, options):
    name, ext, content = case
    check_input(campaign, "mutant" + ext, content, json_output, "mutations", compiled, options)


@fuzz_settings(120)
@_maybe_seed
@given(content=ply_header(), json_output=st.booleans(), compiled=st.booleans())
def test_random_ply_headers(campaign, content, json_output, compiled):
    check_input(campaign, "header.ply", content, json_output, "ply_headers", compiled)


@fuzz_settings(120)
@_maybe_seed
@given(case=text_file(), json_output=st.booleans())
def test_random_keyword_files(campaign, case, json_output):
    ext, content = case
    check_input(campaign, "keywords" + ext, content, json_output, "keyword_files")


def test_every_seed_is_a_mesh_and_every_truncation_is_handled(campaign):
    """The seeds read as meshes; every one cut at 24 evenly spread offsets keeps the contract."""
    for name in SEED_NAMES:
        data = SEEDS[name]
        assert check_input(campaign, "seed" + _ext(name), data, False, "seeds") in (0, 1, 3), name
        for cut in np.unique(np.linspace(1, len(data) - 1, 24).astype(int)):
            check_input(campaign, "cut" + _ext(name), data[:cut], bool(cut % 2), "truncations")


# ---------------------------------------------------------------------------
# Triangle's files: an .ele with its .node and .poly, one of the three mutated


def _triangle_seeds() -> dict[str, dict[str, bytes]]:
    import triangle

    data = Path(triangle.__file__).resolve().parent / "data"
    seeds = {
        name: {
            ext: (data / (name + ext)).read_bytes()
            for ext in (".node", ".ele", ".poly")
            if (data / (name + ext)).exists()
        }
        for name in ("A.1", "face.1", "ell", "spiral.q.1")
    }
    seeds["zero_based_attributes"] = {  # 0-based, attributes everywhere, comments, a .poly listing its vertices
        ".node": b"# four\n4 2 1 1\n0 0 0 0.5 1\n1 1 0 -2 1 # x\n2 1 1 7 1\n\n3 0 1 1e-3 1\n",
        ".ele": b"2 3 2\n0 0 1 2 1 0.5\n1 0 2 3 2 -0.5\n# Generated by hand\n",
        ".poly": b"4 2 0 0\n0 0 0\n1 1 0\n2 1 1\n3 0 1\n2 1\n0 0 2 5\n1 0 1 1\n1\n0 9 9\n0\n",
    }
    return seeds


TRIANGLE_SEEDS = _triangle_seeds()


def check_triangle_set(
    directory: Path, files: dict[str, bytes], json_output: bool, options=(), counter: str = "triangle"
) -> int:
    """The reader and ``delcheck verify`` contract on one .ele/.node/.poly set (mutant.*)."""
    for ext in (".node", ".ele", ".poly"):
        path = directory / ("mutant" + ext)
        if ext in files:
            path.write_bytes(files[ext])
        elif path.exists():
            path.unlink()
    ele = directory / "mutant.ele"
    data = _timed(check_read, ele)
    code = _timed(check_cli, ele, json_output, options)
    assert code == 2 if data is None else code in (0, 1, 3)
    COUNTS[counter] = COUNTS.get(counter, 0) + 1
    COUNTS[f"{counter}:exit{code}"] = COUNTS.get(f"{counter}:exit{code}", 0) + 1
    return code


@fuzz_settings(150)
@_maybe_seed
@given(
    name=st.sampled_from(sorted(TRIANGLE_SEEDS)),
    which=st.sampled_from([".node", ".ele", ".poly"]),
    ops=st.lists(mutation(), min_size=1, max_size=3),
    json_output=st.booleans(),
    options=st.sampled_from(VERIFY_OPTIONS),
)
def test_mutated_triangle_files(campaign, name, which, ops, json_output, options):
    files = dict(TRIANGLE_SEEDS[name])
    content = files.get(which, b"0 2 0 0\n1 0\n1 1 2\n0\n")
    for op in ops:
        content = apply_mutation(content, op)
    files[which] = content
    check_triangle_set(campaign, files, json_output, options, "triangle_mutations")


def test_triangle_seeds_are_meshes_and_every_truncation_is_handled(campaign):
    for name, files in sorted(TRIANGLE_SEEDS.items()):
        assert check_triangle_set(campaign, files, False, (), "triangle_seeds") in (0, 1), name
        for ext, content in files.items():
            for cut in np.unique(np.linspace(0, len(content) - 1, 8).astype(int)):
                check_triangle_set(campaign, {**files, ext: content[:cut]}, bool(cut % 2), (), "triangle_truncations")


# ---------------------------------------------------------------------------
# Valid meshes at extreme scales, through every verify option, ``delcheck star`` and (about one in
# four, when matplotlib is installed) ``delcheck plot``: the contract and the exact verdict

#: Largest |coordinate| drawn here: the largest float. Beyond about 9e307 (half of it) a sum or a
#: difference of two coordinates overflows; the float parts of verify (the hull pre-filter, the
#: report's midpoints and angles, the paper method), of star (its angles) and of plot (the extent,
#: the zoom, matplotlib's axis limits) must neither warn nor report an infinity (fixed findings
#: "overflow-warnings" and "json-infinite-location", tests/fixtures/fuzz/, and the star and plot
#: overflow of docs/robustness.md).
MAX_ABS_COORD = float(np.finfo(np.float64).max)
EXTREME_SCALES = [
    5e-324,
    3 * 2.0**-1074,
    1e-320,
    1e-310,
    2.0**-1000,
    1e-300,
    1e-150,
    1.0,
    1e150,
    1e300,
    2.0**1000,
    1e307,
    4e307,
    2.0**1023,
    1.7e308,
    MAX_ABS_COORD,
]
#: (offset, stretch): the unit-square points become (p + offset) * stretch * scale, so the last one
#: spans [-scale, scale): differences up to twice the largest float.
EXTREME_SHIFTS = [(0.0, 1.0), (-0.5, 1.0), (-1.0, 1.0), (-0.5, 2.0)]
#: ``delcheck plot`` options; an example draws one of these or (about three times in four) no plot, a
#: plot costing 0.1-0.3 s of CPU. None without matplotlib (the optional extra ``delcheck[plot]``).
PLOT_OPTIONS = [(), ("--zoom", "--star", "{vertex}"), ("--repaired",), ("--method", "paper", "--zoom")]
HAVE_MATPLOTLIB = importlib.util.find_spec("matplotlib") is not None


def _strict_json(text: str):
    """json.loads refusing NaN and Infinity (the CLI's json.dumps would write them)."""

    def refuse(constant):
        raise AssertionError(f"{constant} in JSON output: {text[:200]!r}")

    return json.loads(text, parse_constant=refuse)


def run_star(path: Path, vertex: int, json_output: bool, options=()) -> tuple[int, dict | None]:
    """``delcheck star [--merge-duplicates] FILE VERTEX`` in-process, with the contract of verify:
    0/1 and nothing on stderr, 3 with one line (invalid), 2 only for a vertex id out of range
    (click's usage message); JSON is one strict object with finite angle excesses."""
    args = (
        ["star", *(o for o in options if o == "--merge-duplicates")]
        + (["--format", "json"] if json_output else [])
        + [str(path), str(vertex)]
    )
    start = _clock()
    with hang_guard():
        result = CliRunner().invoke(main, args)
    out, err, code = result.stdout, result.stderr, result.exit_code
    assert result.exception is None or isinstance(result.exception, SystemExit), repr(result.exception)
    assert "Traceback" not in err and "Traceback" not in out
    assert code in (0, 1, 2, 3), f"exit {code}: {err!r}"
    doc = None
    if code == 2:
        assert "VERTEX" in err, repr(err)
    elif code == 3:
        assert err.count("\n") == 1 and err.startswith(f"delcheck: {path}: "), repr(err)
    else:
        assert err == "", repr(err)
        if json_output:
            doc = _strict_json(out)
            assert doc["exit_code"] == code and doc["vertex"] == vertex
            assert all(e["angle_excess_deg"] is None or np.isfinite(e["angle_excess_deg"]) for e in doc["edges"])
            assert code == (0 if all(e["delaunay"] for e in doc["edges"]) else 1)
        else:
            assert "nan" not in out.lower() and "inf" not in out.lower(), out
    _slow(start, "star")
    return code, doc


def run_plot(path: Path, out: Path, options=()) -> tuple[int, str]:
    """``delcheck plot [options] FILE OUT.png`` in-process: exit 0 with ``wrote OUT: ...`` and a PNG,
    or 3 with one line (``--repaired`` of a mesh the repair refuses); no RuntimeWarning anywhere
    (matplotlib's included), no warning matplotlib attributes to delcheck (singular axis limits)."""
    import warnings

    out.unlink(missing_ok=True)
    start = _clock()
    with hang_guard(), warnings.catch_warnings():
        warnings.simplefilter("error", RuntimeWarning)
        warnings.filterwarnings("error", module=r"delcheck\.")
        result = CliRunner().invoke(main, ["plot", *options, str(path), str(out)])
    err, code = result.stderr, result.exit_code
    assert result.exception is None or isinstance(result.exception, SystemExit), repr(result.exception)
    assert "Traceback" not in err
    if code == 0:
        assert err.startswith(f"wrote {out}: ") and err.count("\n") == 1, repr(err)
        assert out.read_bytes().startswith(b"\x89PNG\r\n\x1a\n")
    else:
        assert code == 3 and "--repaired" in options, f"exit {code}: {err!r}"
        assert err.count("\n") == 1 and err.startswith(f"delcheck: {path}: ") and not out.exists(), repr(err)
    _slow(start, "plot")
    return code, err


@fuzz_settings(80)
@_maybe_seed
@given(
    n=st.integers(4, 30),
    mesh_seed=st.integers(0, 2**16),
    flips=st.integers(0, 6),
    scale=st.sampled_from(EXTREME_SCALES),
    shift=st.sampled_from(EXTREME_SHIFTS),
    fmt=st.sampled_from(["obj", "off", "ply_ascii", "ply_binary", "vtk", "msh"]),
    options=st.sampled_from(VERIFY_OPTIONS),
    json_output=st.booleans(),
    vertex=st.integers(0, 29),
    plot=st.sampled_from([None] * (3 * len(PLOT_OPTIONS)) + PLOT_OPTIONS),
)
def test_generated_meshes_at_extreme_scales(
    campaign, n, mesh_seed, flips, scale, shift, fmt, options, json_output, vertex, plot
):
    import oracle

    pts, tris = meshgen.random_delaunay(n, mesh_seed)
    tris = meshgen.perturbed(pts, tris, flips, mesh_seed)
    vertex %= n
    offset, stretch = shift
    with np.errstate(all="ignore"):
        points = ((pts + offset) * stretch) * scale
    assert np.isfinite(points).all() and np.abs(points).max() <= MAX_ABS_COORD
    path = campaign / f"extreme.{ {'ply_ascii': 'ply', 'ply_binary': 'ply'}.get(fmt, fmt) }"
    with warnings_off():
        if fmt in meshgen.FORMATS:
            meshgen.write(path, points, tris, fmt)
        else:
            write_mesh(path, points, tris)
    if not json_output:
        _timed(run_verify, path, False, options)  # the text report too
    verified = _timed(run_verify, path, True, options)  # (code, out, err) of verify --format json
    COUNTS["extreme_scales"] = COUNTS.get("extreme_scales", 0) + 1
    beyond_half = bool(np.abs(points).max() > MAX_ABS_COORD / 2)  # differences of coordinates may overflow
    COUNTS["extreme_scales:beyond_half_max"] = COUNTS.get("extreme_scales:beyond_half_max", 0) + beyond_half
    if not json_output:
        _timed(run_star, path, vertex, False, options)
    star_code, star = _timed(run_star, path, vertex, True, options)
    COUNTS[f"extreme_scales:star:exit{star_code}"] = COUNTS.get(f"extreme_scales:star:exit{star_code}", 0) + 1
    plotted = None
    if plot is not None and HAVE_MATPLOTLIB:
        plot_options = tuple(o.format(vertex=vertex) for o in plot)
        plotted = _timed(run_plot, path, campaign / "extreme.png", plot_options)
        if plotted is not None:
            COUNTS[f"extreme_scales:plot:exit{plotted[0]}"] = COUNTS.get(f"extreme_scales:plot:exit{plotted[0]}", 0) + 1
            COUNTS["extreme_scales:plot:beyond_half_max"] = (
                COUNTS.get("extreme_scales:plot:beyond_half_max", 0) + beyond_half
            )
    xy = read_mesh(path).points[:, :2]  # what the file holds (text formats may round)
    distinct = len({tuple(p) for p in xy.tolist()}) == len(xy)
    if not distinct or oracle.mesh_problems(xy, meshgen_ccw_or_none(xy, tris)):
        if not distinct and "--merge-duplicates" in options:  # welded, the mesh may be valid
            assert star_code in (0, 1, 3) and verified[0] in (0, 1, 3)
        else:  # not a valid triangulation: exit 3, whatever the option
            assert (star_code, verified[0]) == (3, 3), (star_code, verified[0], options)
        return
    exact = oracle.non_delaunay_edges(xy, tris)
    # star: exactly the non-Delaunay edges at its vertex, whatever the scale
    assert star_code == (1 if any(vertex in e for e, _ in exact) else 0)
    assert sorted((tuple(sorted(e["edge"])), tuple(e["opposite"])) for e in star["edges"] if not e["delaunay"]) == [
        (e, o) for e, o in exact if vertex in e
    ]
    if plotted is not None:
        assert plotted[0] == 0
        if "--method" not in plot:  # the exact method's red edges
            assert f": {len(exact)} non-Delaunay edges in red" in plotted[1]
    code, out, _ = verified
    doc = json.loads(out)
    if "--tolerance" in options or "paper" in options:
        assert code in (0, 1, 3)
        return
    assert [(tuple(e["edge"]), tuple(e["opposite"])) for e in doc["non_delaunay_edges"]] == exact
    if "--constrained" in options:
        delaunay = not exact
    else:
        delaunay = not exact and oracle.is_convex_hull_boundary(xy, tris)
    assert doc["delaunay"] == delaunay and code == (0 if delaunay else 1)


def meshgen_ccw_or_none(xy, tris):
    """The triangles in counter-clockwise order, or a degenerate marker mesh_problems rejects."""
    try:
        return meshgen.ccw(xy, tris)
    except ValueError:
        return np.array([[0, 0, 0]])


# ---------------------------------------------------------------------------
# Absurd counts, in a subprocess with 2 GB of address space

ABSURD = {
    "counts.off": b"OFF\n999999999999 999999999999 0\n0 0 0\n",
    "faces.off": b"OFF\n3 999999999999 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n",
    "int64.off": b"OFF\n9223372036854775807 1 0\n0 0 0\n",
    "negative.off": b"OFF\n-3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n",
    "vertices_ascii.ply": b"ply\nformat ascii 1.0\nelement vertex 99999999999\nproperty double x\n"
    b"property double y\nproperty double z\nend_header\n0 0 0\n1 0 0\n",
    "vertices_le.ply": b"ply\nformat binary_little_endian 1.0\nelement vertex 99999999999\nproperty double x\n"
    b"property double y\nproperty double z\nelement face 1\n"
    b"property list uchar int vertex_indices\nend_header\n" + bytes(100),
    "vertices_be.ply": b"ply\nformat binary_big_endian 1.0\nelement vertex 99999999999\nproperty double x\n"
    b"property double y\nproperty double z\nend_header\n" + bytes(100),
    "faces_le.ply": b"ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty double x\n"
    b"property double y\nproperty double z\nelement face 4294967295\n"
    b"property list uchar int vertex_indices\nend_header\n" + bytes(72) + b"\x03" + bytes(12),
    "list_uint_count.ply": b"ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty double x\n"
    b"property double y\nproperty double z\nelement face 1\n"
    b"property list uint int vertex_indices\nend_header\n" + bytes(72) + struct.pack("<I", 4000000000) + bytes(12),
    "faces_ascii.ply": b"ply\nformat ascii 1.0\nelement vertex 3\nproperty double x\nproperty double y\n"
    b"property double z\nelement face 99999999999\nproperty list uchar int vertex_indices\n"
    b"end_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n",
    "huge_list_ascii.ply": b"ply\nformat ascii 1.0\nelement vertex 3\nproperty double x\nproperty double y\n"
    b"property double z\nelement face 1\nproperty list uint int vertex_indices\n"
    b"end_header\n0 0 0\n1 0 0\n0 1 0\n4000000000 0 1 2\n",
    "points.vtk": b"# vtk DataFile Version 4.2\nx\nASCII\nDATASET UNSTRUCTURED_GRID\nPOINTS 99999999999 double\n"
    b"0 0 0 1 0 0 0 1 0\nCELLS 1 4\n3 0 1 2\nCELL_TYPES 1\n5\n",
    "cells.vtk": b"# vtk DataFile Version 4.2\nx\nASCII\nDATASET UNSTRUCTURED_GRID\nPOINTS 3 double\n"
    b"0 0 0 1 0 0 0 1 0\nCELLS 99999999999 99999999999\n3 0 1 2\nCELL_TYPES 1\n5\n",
    "points_binary.vtk": b"# vtk DataFile Version 4.2\nx\nBINARY\nDATASET UNSTRUCTURED_GRID\n"
    b"POINTS 99999999999 double\n" + bytes(72) + b"\n",
    "nodes22.msh": b"$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$Nodes\n99999999999\n1 0 0 0\n$EndNodes\n",
    "nodes22_binary.msh": b"$MeshFormat\n2.2 1 8\n\x01\x00\x00\x00\n$EndMeshFormat\n$Nodes\n99999999999\n"
    + bytes(64)
    + b"\n$EndNodes\n",
    "elements22.msh": b"$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$Nodes\n3\n1 0 0 0\n2 1 0 0\n3 0 1 0\n$EndNodes\n"
    b"$Elements\n99999999999\n1 2 2 0 1 1 2 3\n$EndElements\n",
    "nodes41.msh": b"$MeshFormat\n4.1 0 8\n$EndMeshFormat\n$Nodes\n1 99999999999 1 99999999999\n"
    b"2 1 0 99999999999\n1\n0 0 0\n$EndNodes\n",
    "nodes41_binary.msh": b"$MeshFormat\n4.1 1 8\n\x01\x00\x00\x00\n$EndMeshFormat\n$Nodes\n"
    + struct.pack("<4Q", 1, 99999999999, 1, 99999999999)
    + bytes(64)
    + b"\n$EndNodes\n",
    "points.vtu": b'<?xml version="1.0"?>\n<VTKFile type="UnstructuredGrid" version="0.1" byte_order="LittleEndian">'
    b'<UnstructuredGrid><Piece NumberOfPoints="99999999999" NumberOfCells="1"><Points>'
    b'<DataArray type="Float64" NumberOfComponents="3" format="ascii">0 0 0 1 0 0 0 1 0</DataArray>'
    b'</Points><Cells><DataArray type="Int64" Name="connectivity" format="ascii">0 1 2</DataArray>'
    b'<DataArray type="Int64" Name="offsets" format="ascii">3</DataArray>'
    b'<DataArray type="UInt8" Name="types" format="ascii">5</DataArray></Cells></Piece>'
    b"</UnstructuredGrid></VTKFile>\n",
    "vertices.mesh": b"MeshVersionFormatted 2\nDimension 3\nVertices\n99999999999\n0 0 0 0\nEnd\n",
    "triangles.mesh": b"MeshVersionFormatted 2\nDimension 3\nVertices\n3\n0 0 0 0\n1 0 0 0\n0 1 0 0\n"
    b"Triangles\n99999999999\n1 2 3 0\nEnd\n",
    "facets.stl": b"\x00" * 80 + struct.pack("<I", 4294967295) + bytes(50),
}

_ABSURD_SCRIPT = textwrap.dedent("""
    import json, resource, sys, time
    resource.setrlimit(resource.RLIMIT_AS, (2 << 30, resource.getrlimit(resource.RLIMIT_AS)[1]))
    from click.testing import CliRunner
    from delcheck.cli import main
    out = []
    for path in sys.argv[1:]:
        t = time.perf_counter()
        r = CliRunner().invoke(main, ["verify", path])
        out.append({"path": path, "code": r.exit_code, "stderr": r.stderr, "stdout": r.stdout,
                    "exception": None if r.exception is None or isinstance(r.exception, SystemExit)
                    else repr(r.exception), "seconds": time.perf_counter() - t})
    rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    print(json.dumps({"results": out, "maxrss_kb": rss}))
""")


def _run_limited(paths: list[Path], timeout: float = 120.0) -> dict:
    proc = subprocess.run(
        [sys.executable, "-c", _ABSURD_SCRIPT, *map(str, paths)],
        capture_output=True,
        text=True,
        timeout=timeout,
        cwd=ROOT,
    )
    assert proc.returncode == 0, proc.stderr[-3000:]
    return json.loads(proc.stdout.splitlines()[-1])


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="RLIMIT_AS semantics")
def test_absurd_counts_under_a_2gb_address_space_limit(tmp_path):
    paths = []
    for name, content in sorted(ABSURD.items()):
        path = tmp_path / name
        path.write_bytes(content)
        paths.append(path)
    report = _run_limited(paths)
    problems = []
    for r in report["results"]:
        err = r["stderr"]
        ok = (
            r["exception"] is None
            and r["code"] in (2, 3)
            and "Traceback" not in err
            and err.count("\n") == 1
            and err.startswith(f"delcheck: {r['path']}: ")
            and r["seconds"] < TIME_LIMIT
        )
        if not ok:
            problems.append(r)
    COUNTS["absurd_counts"] = len(report["results"])
    assert not problems, json.dumps(problems, indent=1)
    assert report["maxrss_kb"] * 1024 < (1 << 30)


# ---------------------------------------------------------------------------
# Reproducers of past findings


def _reproducers() -> list[Path]:
    """The fixed findings' reproducers (tests/fixtures/fuzz/*; open ones are in open/, not replayed)."""
    return sorted(p for p in REPRODUCERS.glob("*") if p.is_file() and p.name != "README.md")


@pytest.mark.parametrize("path", _reproducers(), ids=lambda p: p.name)
def test_fixture_reproducers(campaign, path):
    for options in ((), ("--method", "paper")):
        check_input(campaign, path.name, path.read_bytes(), False, "reproducers", options=options)
        check_input(campaign, path.name, path.read_bytes(), True, "reproducers", options=options)
