"""Tests of delcheck.io: reading, writing, projection, and the example meshes."""

from __future__ import annotations

import contextlib
import os
import shutil
import signal
import stat
import subprocess
import sys
from pathlib import Path
from unittest import mock

import meshio
import numpy as np
import pytest

import delcheck.io as dio
from delcheck.errors import ReadError, WriteError
from delcheck.io import read_mesh, write_mesh
from delcheck.meshdata import MeshData, Projection, project_to_plane

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"


class Hang(BaseException):
    """Raised by the alarm; a BaseException so that read_mesh cannot turn it into a ReadError."""


@pytest.fixture(autouse=True)
def no_hang():
    """Fail (instead of hanging forever) if a read spins: meshio has readers that loop at EOF."""
    if not hasattr(signal, "SIGALRM"):
        yield
        return

    def on_alarm(signum, frame):
        raise Hang("test took more than 60 s: a reader is probably looping at end of file")

    old = signal.signal(signal.SIGALRM, on_alarm)
    signal.alarm(60)
    try:
        yield
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, old)


def tricky_points(d: int, n: int = 30, seed: int = 0) -> np.ndarray:
    """Points whose coordinates need all 17 digits (and some extremes) to round-trip."""
    rng = np.random.default_rng(seed)
    pts = rng.random((n, 3)) * 10 - 5
    pts[0] = [0.1, 0.2, 0.3]
    pts[1] = [1 / 3, 2 / 3, -1 / 7]
    pts[2] = [1e-300, -5e-324, 2.0**53 + 2]
    pts[3] = [-0.0, 1e300, 123456789.123456789]
    return pts[:, :d].copy()


def fan(n: int) -> np.ndarray:
    return np.array([[0, i, i + 1] for i in range(1, n - 1)], dtype=np.int64)


# (id, extension, forced write format or None, binary flag, keeps 2D points, stores point data)
FORMATS = [
    ("obj", ".obj", None, True, False, False),
    ("ply-binary", ".ply", None, True, False, True),
    ("ply-ascii", ".ply", None, False, False, True),
    ("off", ".off", None, True, False, False),
    ("vtk-binary", ".vtk", None, True, False, True),
    ("vtk-ascii", ".vtk", None, False, False, True),
    ("vtu", ".vtu", None, True, False, True),
    ("gmsh-binary", ".msh", None, True, False, True),
    ("gmsh-ascii", ".msh", None, False, False, True),
    ("tecplot", ".dat", None, True, True, True),
    ("medit", ".mesh", None, True, True, False),
]


@pytest.mark.parametrize("d", [2, 3])
@pytest.mark.parametrize("fid,ext,fmt,binary,keeps_2d,has_point_data", FORMATS, ids=[f[0] for f in FORMATS])
def test_round_trip(tmp_path, d, fid, ext, fmt, binary, keeps_2d, has_point_data):
    pts = tricky_points(d)
    tris = fan(len(pts))
    u = np.linspace(-1.0, 1.0, len(pts)) / 3
    path = tmp_path / f"mesh{ext}"
    write_mesh(path, pts, tris, point_data={"u": u}, file_format=fmt, binary=binary)
    assert sorted(os.listdir(tmp_path)) == [path.name]  # no temporary file left behind

    mesh = read_mesh(path)
    assert isinstance(mesh, MeshData)
    assert mesh.path == str(path)
    assert mesh.points.dtype == np.float64 and mesh.triangles.dtype == np.int64
    assert mesh.points.shape[0] == len(pts)
    assert np.array_equal(mesh.points[:, :d], pts)  # exact, bit for bit
    assert np.array_equal(np.signbit(mesh.points[:, :d]), np.signbit(pts))
    if d == 2 and not keeps_2d:
        assert mesh.points.shape[1] == 3 and np.all(mesh.points[:, 2] == 0)
    else:
        assert mesh.points.shape[1] == d
    assert np.array_equal(mesh.triangles, tris)
    assert mesh.lines.shape == (0, 2) and mesh.lines.dtype == np.int64
    assert mesh.ignored_cells == {}
    if has_point_data:
        assert np.array_equal(mesh.point_data["u"], u)
    expected_kind = "height_field" if d == 3 else ("2d" if keeps_2d else "planar")
    assert project_to_plane(mesh.points).kind == expected_kind


def test_msh_means_gmsh(tmp_path):
    path = tmp_path / "m.msh"
    write_mesh(path, tricky_points(2), fan(30))
    assert path.read_bytes().startswith(b"$MeshFormat")  # Gmsh, not meshio's first pick ANSYS
    assert read_mesh(path).file_format == "gmsh"


@pytest.mark.parametrize("name,binary", [("m.obj", True), ("m.off", True), ("m.ply", False), ("m.ply", True)])
def test_text_formats_written_by_the_fast_writers_read_back_bit_for_bit(tmp_path, name, binary):
    pts = tricky_points(2)
    path = tmp_path / name
    write_mesh(path, pts, fan(30), point_data={"u": np.linspace(-1, 1, 30) / 3}, binary=binary)
    assert b"written by delcheck" in path.read_bytes()[:100]  # the fast writer, not meshio's
    for fast in (True, False):
        with mock.patch.object(dio._fast, "read", return_value=None) if not fast else contextlib.nullcontext():
            back = read_mesh(path)
        assert np.array_equal(back.points[:, :2], pts) and np.array_equal(
            np.signbit(back.points[:, :2]), np.signbit(pts)
        )
        assert not back.points[:, 2].any() and np.array_equal(back.triangles, fan(30))


def test_ply_binary_by_default_and_ascii_on_request(tmp_path):
    write_mesh(tmp_path / "b.ply", tricky_points(3), fan(30))
    write_mesh(tmp_path / "a.ply", tricky_points(3), fan(30), binary=False)
    assert b"format binary_" in (tmp_path / "b.ply").read_bytes()[:100]
    assert b"format ascii 1.0" in (tmp_path / "a.ply").read_bytes()[:100]


def test_fast_extension_table_is_meshios():
    # io tells OBJ, OFF and PLY from the extension without importing meshio
    assert {ext: [fmt] for ext, fmt in dio._FAST_EXTENSIONS.items()} == {
        ext: fmts for ext, fmts in meshio.extension_to_filetypes.items() if ext.endswith(tuple(dio._FAST_EXTENSIONS))
    }
    readers, writers = dio._meshio_tables()
    assert set(dio._FAST_EXTENSIONS.values()) <= set(readers) & set(writers)


def _bits(a):
    return np.ascontiguousarray(a).view(np.uint8)


@pytest.mark.parametrize("d", [2, 3])
def test_binary_ply_output_is_meshios_layout_and_reads_back_bit_for_bit(tmp_path, d):
    pts = tricky_points(d)
    tris = fan(30)
    u = np.linspace(-1, 1, 30)
    ours, theirs = tmp_path / "ours.ply", tmp_path / "theirs.ply"
    write_mesh(ours, pts, tris, point_data={"u": u, "k": np.arange(30, dtype=np.int32)})
    pts3 = pts if d == 3 else np.column_stack([pts, np.zeros(30)])
    meshio.write(
        theirs,
        meshio.Mesh(
            pts3, [("triangle", tris.astype(np.int32))], point_data={"u": u, "k": np.arange(30, dtype=np.int32)}
        ),
        binary=True,
    )
    assert b"written by delcheck" in ours.read_bytes()[:200]  # the fast writer, not meshio's

    def unstamped(path):
        return b"\n".join(line for line in path.read_bytes().split(b"\n") if not line.startswith(b"comment"))

    assert unstamped(ours) == unstamped(theirs)
    back = meshio.read(ours)
    assert np.array_equal(_bits(back.points), _bits(pts3))
    assert np.array_equal(back.cells_dict["triangle"], tris)
    assert np.array_equal(_bits(back.point_data["u"]), _bits(u)) and back.point_data["k"].dtype == np.int32


def test_binary_ply_with_lines_or_cell_data_is_written_by_meshio(tmp_path):
    path = tmp_path / "m.ply"
    write_mesh(path, tricky_points(3), fan(30), lines=np.array([[0, 1]]))
    assert b"written by delcheck" not in path.read_bytes()[:300]
    assert len(read_mesh(path).lines) == 1


def test_ply_and_obj_read_and_obj_off_ply_write_do_not_import_meshio(tmp_path):
    code = (
        "import sys, numpy as np\n"
        "from delcheck.io import read_mesh, write_mesh\n"
        "pts = np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]])\n"
        f"d = {str(tmp_path)!r}\n"
        "write_mesh(d + '/t.ply', pts, np.array([[0, 1, 2]]))\n"
        "for name in ('w.obj', 'w.off'):\n"
        "    write_mesh(d + '/' + name, pts, np.array([[0, 1, 2]]))\n"
        "write_mesh(d + '/w.ply', pts, np.array([[0, 1, 2]]), binary=False)\n"
        "open(d + '/t.obj', 'w').write('v 0 0 0\\nv 1 0 0\\nv 0 1 0\\nf 1 2 3\\n')\n"
        "assert len(read_mesh(d + '/t.ply').triangles) == 1 and len(read_mesh(d + '/t.obj').triangles) == 1\n"
        "assert read_mesh(d + '/t.ply', file_format='ply').file_format == 'ply'\n"
        "print('meshio' in sys.modules)\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "False"


def test_forced_format_overrides_extension(tmp_path):
    path = tmp_path / "mesh.txt"
    write_mesh(path, tricky_points(2), fan(30), file_format="off")
    assert path.read_bytes().startswith(b"OFF")
    with pytest.raises(ReadError, match="unknown file extension"):
        read_mesh(path)
    mesh = read_mesh(path, file_format="off")
    assert mesh.file_format == "off" and len(mesh.triangles) == 28


def test_point_and_triangle_data_vtk(tmp_path):
    pts, tris = tricky_points(3), fan(30)
    vec = np.arange(90, dtype=np.float64).reshape(30, 3) / 7
    ids = np.arange(30, dtype=np.int32) * 3
    cell = np.arange(28, dtype=np.float64) / 9
    for name in ("d.vtk", "d.vtu", "d.msh"):
        write_mesh(tmp_path / name, pts, tris, point_data={"vec": vec, "ids": ids}, triangle_data={"quality": cell})
        mesh = read_mesh(tmp_path / name)
        assert np.array_equal(mesh.point_data["vec"], vec), name
        assert np.array_equal(mesh.point_data["ids"], ids), name
        assert np.array_equal(mesh.triangle_data["quality"], cell), name


def test_ply_point_data_types(tmp_path):
    pts, tris = tricky_points(3), fan(30)
    data = {
        "f64": np.linspace(0, 1, 30) / 3,
        "i32": np.arange(30, dtype=np.int32) - 7,
        "u8": np.arange(30, dtype=np.uint8),
    }
    for binary in (True, False):
        write_mesh(tmp_path / "p.ply", pts, tris, point_data=data, binary=binary)
        mesh = read_mesh(tmp_path / "p.ply")
        for key, value in data.items():
            assert np.array_equal(mesh.point_data[key], value), (key, binary)


def test_mixed_cells_are_split_and_counted(tmp_path):
    points = np.array([[0, 0], [1, 0], [1, 1], [0, 1], [2, 0], [2, 1]], dtype=float)
    cells = [
        ("triangle", np.array([[0, 1, 2]])),
        ("line", np.array([[0, 1], [1, 2]])),
        ("quad", np.array([[1, 4, 5, 2]])),
        ("vertex", np.array([[3]])),
        ("triangle", np.array([[0, 2, 3], [2, 5, 3]])),
    ]
    cell_data = {"tag": [np.array([7.0]), np.array([1.0, 2.0]), np.array([3.0]), np.array([4.0]), np.array([8.0, 9.0])]}
    path = tmp_path / "mixed.vtk"
    meshio.write_points_cells(path, points, cells, cell_data=cell_data)
    mesh = read_mesh(path)
    assert mesh.triangles.tolist() == [[0, 1, 2], [0, 2, 3], [2, 5, 3]]  # concatenated in file order
    assert mesh.lines.tolist() == [[0, 1], [1, 2]]
    assert mesh.ignored_cells == {"quad": 1, "vertex": 1}
    assert mesh.triangle_data["tag"].tolist() == [7.0, 8.0, 9.0]  # aligned with triangles


def test_no_triangles(tmp_path):
    path = tmp_path / "lines.vtk"
    meshio.write_points_cells(path, np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0]]), [("line", np.array([[0, 1]]))])
    mesh = read_mesh(path)
    assert mesh.triangles.shape == (0, 3) and mesh.triangles.dtype == np.int64
    assert mesh.lines.tolist() == [[0, 1]]


def test_indices_kept_even_out_of_range(tmp_path):
    path = tmp_path / "bad.obj"
    path.write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nf 1 2 9\nf 0 1 2\n")
    mesh = read_mesh(path)
    # OBJ is 1-based; meshio subtracts 1: index 9 -> 8 (out of range), 0 -> -1, kept
    assert mesh.triangles.tolist() == [[0, 1, 2], [0, 1, 8], [-1, 0, 1]]
    assert mesh.triangles.dtype == np.int64


def test_ply_int32_indices_become_int64(tmp_path):
    path = tmp_path / "i.ply"
    write_mesh(path, tricky_points(3), fan(30))
    assert b"int32 vertex_indices" in path.read_bytes()[:400]
    assert read_mesh(path).triangles.dtype == np.int64


def test_non_finite_coordinates_kept(tmp_path):
    path = tmp_path / "nan.obj"
    path.write_text("v nan 0 0\nv inf 0 0\nv 0 -inf 0\nf 1 2 3\n")
    pts = read_mesh(path).points
    assert np.isnan(pts[0, 0]) and pts[1, 0] == np.inf and pts[2, 1] == -np.inf


def test_float32_coordinates_read_exactly(tmp_path):
    pts = np.array([[0.1, 0.2, 0.0], [1.3, 0.7, 0.0], [0.3, 1.9, 0.0]], dtype=np.float32)
    path = tmp_path / "f32.ply"
    meshio.write_points_cells(path, pts, [("triangle", np.array([[0, 1, 2]], dtype=np.int32))])
    mesh = read_mesh(path)
    assert mesh.points.dtype == np.float64
    assert np.array_equal(mesh.points, pts.astype(np.float64))


def test_obj_two_coordinates(tmp_path):
    path = tmp_path / "flat.obj"
    path.write_text("v 0 0\nv 1 0\nv 0 1\nf 1 2 3\n")
    mesh = read_mesh(path)
    assert mesh.points.shape == (3, 2)
    assert project_to_plane(mesh.points).kind == "2d"


def test_obj_four_coordinates_rejected(tmp_path):
    path = tmp_path / "w.obj"
    path.write_text("v 0 0 0 1\nv 1 0 0 1\nv 0 1 0 1\nf 1 2 3\n")
    with pytest.raises(ReadError, match="4 coordinates"):
        read_mesh(path)


# ---------------------------------------------------------------------------
# Read errors


def _ply_binary_bytes(tmp_path) -> bytes:
    path = tmp_path / "src.ply"
    write_mesh(path, tricky_points(3, n=10), fan(10))
    return path.read_bytes()


def bad_files(tmp_path):
    rng = np.random.default_rng(7)
    garbage = rng.integers(0, 256, 2000, dtype=np.uint8).tobytes()
    ply = _ply_binary_bytes(tmp_path)
    header_end = ply.index(b"end_header\n") + len(b"end_header\n")
    vertex_bytes = 10 * 3 * 8
    face_bytes = 13  # uint8 count + 3 int32
    return {
        "empty.obj": b"",
        "empty.ply": b"",
        "empty.off": b"",
        "garbage.obj": garbage,
        "garbage.ply": garbage,
        "garbage.off": garbage,
        "text.obj": b"this is not a mesh\n",
        "text.ply": b"this is not a mesh\n",
        "text.off": b"this is not a mesh\n",
        "header_only.ply": b"ply\nformat ascii 1.0\n",  # meshio alone loops forever here
        "off_only.off": b"OFF\n",  # and here
        "off_short.off": b"OFF\n3 1 0\n0 0 0\n1 0 0\n",
        "trunc_header.ply": ply[: header_end - 20],
        "trunc_vertex_mid.ply": ply[: header_end + 100],
        "trunc_vertex_boundary.ply": ply[: header_end + 5 * 24],
        "trunc_faces_none.ply": ply[: header_end + vertex_bytes],
        "trunc_face_boundary.ply": ply[: header_end + vertex_bytes + 3 * face_bytes],
        "trunc_face_mid.ply": ply[: header_end + vertex_bytes + 3 * face_bytes + 5],
        "trunc_last_byte.ply": ply[:-1],
        "trunc.msh": b"$MeshFormat\n4.1 0 8\n$EndMeshFormat\n$Nodes\n1 3 1 3\n",
        "unknown.xyz": b"1 2 3\n",
        "noextension": b"v 0 0 0\n",
    }


def test_bad_files_raise_read_error_quietly(tmp_path, capfd):
    for name, content in bad_files(tmp_path).items():
        path = tmp_path / name
        path.write_bytes(content)
        capfd.readouterr()
        with pytest.raises(ReadError) as info:
            read_mesh(path)
        out, err = capfd.readouterr()
        assert out == "" and err == "", (name, out, err)
        message = str(info.value)
        assert message and "\n" not in message and str(tmp_path) not in message, (name, message)
        assert info.value.exit_code == 2


@pytest.mark.parametrize(
    "name,pattern",
    [
        ("empty.obj", "empty file"),
        ("text.obj", "no vertices"),
        ("garbage.ply", "not a valid ply file"),
        ("header_only.ply", "unexpected end of file"),
        ("off_only.off", "unexpected end of file"),
        ("trunc_vertex_boundary.ply", "truncated"),
        ("trunc_faces_none.ply", "truncated"),
        ("trunc_face_boundary.ply", "truncated"),
        ("unknown.xyz", "unknown file extension '.xyz'"),
        ("noextension", "no file extension"),
    ],
)
def test_read_error_messages(tmp_path, name, pattern):
    path = tmp_path / name
    path.write_bytes(bad_files(tmp_path)[name])
    with pytest.raises(ReadError, match=pattern):
        read_mesh(path)


@pytest.mark.parametrize("binary", [True, False])
def test_truncated_vertex_only_ply(tmp_path, binary):
    # without faces meshio notices nothing when the vertex list is cut short: the header count does
    path = tmp_path / "cloud.ply"
    meshio.write_points_cells(path, tricky_points(3, n=10), [], binary=binary)
    data = path.read_bytes()
    assert len(read_mesh(path).points) == 10
    end = data.index(b"end_header\n") + len(b"end_header\n")
    cut = end + 6 * 24 if binary else end + sum(len(line) + 1 for line in data[end:].split(b"\n")[:6])
    path.write_bytes(data[:cut])
    with pytest.raises(ReadError, match="header declares 10 vertices, found 6"):
        read_mesh(path)


def test_missing_file_and_directory(tmp_path, capfd):
    with pytest.raises(ReadError, match="no such file"):
        read_mesh(tmp_path / "nope.ply")
    (tmp_path / "dir.obj").mkdir()
    with pytest.raises(ReadError, match="directory"):
        read_mesh(tmp_path / "dir.obj")
    with pytest.raises(ReadError, match="directory"):
        read_mesh(tmp_path)
    assert capfd.readouterr() == ("", "")


def test_unknown_forced_format(tmp_path):
    path = tmp_path / "a.obj"
    path.write_text("v 0 0 0\n")
    with pytest.raises(ReadError, match="unknown format 'nonsense'"):
        read_mesh(path, file_format="nonsense")


@pytest.fixture
def shared_dir():
    """A directory every user may enter (pytest's tmp_path is private to its owner), removed after."""
    import tempfile

    path = Path(tempfile.mkdtemp(prefix="delcheck-permissions-"))
    path.chmod(0o755)
    yield path
    for sub in path.rglob("*"):
        with contextlib.suppress(OSError):
            sub.chmod(0o755)
    shutil.rmtree(path, ignore_errors=True)


def unprivileged(fn):
    """Call ``fn`` as a user the file modes apply to; return ("ok", repr) or ("raised", type name, message).

    Root ignores file modes (CI runs as root), so as root ``fn`` runs in a
    forked child that first becomes the user nobody; otherwise in this process.
    """
    import pickle

    def outcome():
        try:
            return ("ok", repr(fn()))
        except Exception as exc:  # noqa: BLE001 - reported to the test, which asserts on it
            return ("raised", type(exc).__name__, str(exc))

    if os.geteuid() != 0:
        return outcome()
    read_end, write_end = os.pipe()
    pid = os.fork()
    if pid == 0:  # the child: never returns into pytest
        try:
            os.close(read_end)
            os.setgroups([])
            os.setgid(65534)
            os.setuid(65534)
            os.write(write_end, pickle.dumps(outcome()))
        finally:
            os._exit(0)
    os.close(write_end)
    with os.fdopen(read_end, "rb") as f:
        data = f.read()
    os.waitpid(pid, 0)
    return pickle.loads(data)


@pytest.mark.skipif(os.name != "posix", reason="POSIX file modes (and fork, to drop root's privileges)")
def test_unreadable_file(shared_dir):
    path = shared_dir / "secret.obj"
    path.write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")
    path.chmod(0o644)
    assert unprivileged(lambda: len(read_mesh(path).triangles)) == ("ok", "1")  # readable: the control
    path.chmod(0)
    outcome = unprivileged(lambda: read_mesh(path))
    assert outcome[:2] == ("raised", "ReadError") and "permission denied" in outcome[2], outcome


def test_eof_guard_is_removed_after_reading(tmp_path):
    from meshio import _files
    from meshio.off import _off
    from meshio.ply import _ply

    path = tmp_path / "h.ply"
    path.write_bytes(b"ply\nformat ascii 1.0\n")
    with pytest.raises(ReadError):
        read_mesh(path)
    assert _ply.open_file is _files.open_file and _off.open_file is _files.open_file
    assert "open" not in vars(_ply) and "open" not in vars(_off)


def test_guarded_files_behave_like_files(tmp_path):
    path = tmp_path / "t.txt"
    path.write_text("a\nb\n")
    with dio._guarded_open(path) as f:
        assert f.readline() == "a\n" and list(f) == ["b\n"]
        f.seek(0)
        assert f.read() == "a\nb\n"
        for _ in range(dio._EOF_LIMIT):  # reading at the end is fine, many times
            assert f.readline() == ""
        with pytest.raises(dio._EndOfFileLoop):  # but not endlessly
            f.readline()
    with dio._guarded_open(path, "rb") as f:
        assert f.read() == b"a\nb\n"


# ---------------------------------------------------------------------------
# Write errors and atomicity


def test_write_into_missing_directory(tmp_path):
    with pytest.raises(WriteError, match="directory does not exist") as info:
        write_mesh(tmp_path / "no" / "such" / "m.ply", tricky_points(2), fan(30))
    assert info.value.exit_code == 2
    assert not (tmp_path / "no").exists()


def test_write_unknown_format(tmp_path):
    with pytest.raises(WriteError, match="unknown output format"):
        write_mesh(tmp_path / "m.xyz", tricky_points(2), fan(30))
    with pytest.raises(WriteError, match="unknown output format 'nonsense'"):
        write_mesh(tmp_path / "m.ply", tricky_points(2), fan(30), file_format="nonsense")
    with pytest.raises(WriteError, match="several files"):
        write_mesh(tmp_path / "m.node", tricky_points(3), fan(30))
    assert os.listdir(tmp_path) == []


def test_write_onto_directory(tmp_path):
    (tmp_path / "d.ply").mkdir()
    with pytest.raises(WriteError, match="directory"):
        write_mesh(tmp_path / "d.ply", tricky_points(2), fan(30))


@pytest.mark.skipif(os.name != "posix", reason="POSIX file modes (and fork, to drop root's privileges)")
def test_write_into_read_only_directory(shared_dir):
    ro = shared_dir / "ro"
    ro.mkdir()
    ro.chmod(0o777)
    assert unprivileged(lambda: write_mesh(ro / "m.ply", tricky_points(2), fan(30))) == ("ok", "None")  # the control
    (ro / "m.ply").unlink()
    ro.chmod(0o555)
    outcome = unprivileged(lambda: write_mesh(ro / "m.ply", tricky_points(2), fan(30)))
    assert outcome[:2] == ("raised", "WriteError") and "permission denied" in outcome[2], outcome
    assert os.listdir(ro) == []


def test_write_permission_denied_simulated(tmp_path, monkeypatch):
    real_open = os.open

    def deny(path, *args, **kwargs):
        if str(path).startswith(str(tmp_path)):
            raise PermissionError(13, "Permission denied", str(path))
        return real_open(path, *args, **kwargs)

    monkeypatch.setattr(os, "open", deny)
    with pytest.raises(WriteError, match="permission denied"):
        write_mesh(tmp_path / "m.ply", tricky_points(2), fan(30))
    monkeypatch.undo()
    assert os.listdir(tmp_path) == []


@pytest.mark.parametrize("writer", ["fast", "fast-ascii", "meshio"])
@pytest.mark.parametrize("exc", [RuntimeError("disk on fire"), SystemExit(1), KeyboardInterrupt()])
def test_failed_write_leaves_target_and_no_temp(tmp_path, monkeypatch, exc, writer):
    # binary and ASCII PLY go through the fast writers; meshio's when they decline
    target = tmp_path / "keep.ply"
    target.write_bytes(b"original content")
    seen = []

    def partial_then_fail(filename, *args, **kwargs):
        seen.append(str(filename))
        with open(filename, "wb") as f:
            f.write(b"ply\nformat binary_little_endian 1.0\nelement vertex 99\n")  # a partial file
        raise exc

    import delcheck.formats.ply as fast_ply

    if writer == "fast":
        monkeypatch.setattr(fast_ply, "write_binary", partial_then_fail)
    elif writer == "fast-ascii":
        monkeypatch.setattr(fast_ply, "write_ascii", partial_then_fail)
    else:
        monkeypatch.setattr(dio._fast, "write", lambda *args, **kwargs: False)  # the fast writers decline
        monkeypatch.setattr(meshio, "write", partial_then_fail)
    expected = KeyboardInterrupt if isinstance(exc, KeyboardInterrupt) else WriteError
    with pytest.raises(expected):
        write_mesh(target, tricky_points(2), fan(30), binary=writer == "fast")
    assert seen and seen[0] != str(target) and seen[0].endswith(".ply")  # a temp file, same suffix
    assert Path(seen[0]).parent == tmp_path  # in the same directory
    assert target.read_bytes() == b"original content"
    assert os.listdir(tmp_path) == ["keep.ply"]


def test_failed_rename_removes_temp(tmp_path, monkeypatch):
    def broken_replace(src, dst):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(os, "replace", broken_replace)
    with pytest.raises(WriteError, match="No space left"):
        write_mesh(tmp_path / "m.obj", tricky_points(2), fan(30))
    monkeypatch.undo()
    assert os.listdir(tmp_path) == []


def test_meshio_failure_becomes_write_error(tmp_path):
    # meshio's su2 writer crashes on 3D points (TypeError inside meshio)
    with pytest.raises(WriteError, match="cannot write su2"):
        write_mesh(tmp_path / "m.su2", tricky_points(3), fan(30))
    assert os.listdir(tmp_path) == []


def test_overwrite_replaces_content(tmp_path):
    target = tmp_path / "m.off"
    target.write_text("old")
    write_mesh(target, tricky_points(2), fan(30))
    assert len(read_mesh(target).triangles) == 28
    assert os.listdir(tmp_path) == ["m.off"]


@pytest.mark.skipif(os.name != "posix", reason="POSIX modes")
def test_new_file_mode_follows_umask(tmp_path):
    old = os.umask(0o027)
    try:
        write_mesh(tmp_path / "m.ply", tricky_points(2), fan(30))
    finally:
        os.umask(old)
    assert stat.S_IMODE((tmp_path / "m.ply").stat().st_mode) == 0o640


@pytest.mark.skipif(os.name != "posix", reason="symlinks")
def test_symlink_target_is_followed(tmp_path):
    real = tmp_path / "real.obj"
    real.write_text("old")
    link = tmp_path / "link.obj"
    link.symlink_to(real)
    write_mesh(link, tricky_points(2), fan(30))
    assert link.is_symlink()
    assert len(read_mesh(real).triangles) == 28


def test_write_is_quiet(tmp_path, capfd):
    # meshio warns on 2D points for OFF/VTK and on int64 -> int32 for PLY
    for name in ("q.off", "q.vtk", "q.ply", "q.obj", "q.msh"):
        write_mesh(tmp_path / name, tricky_points(2), fan(30))
    assert capfd.readouterr() == ("", "")


def test_write_2d_obj_where_meshio_alone_fails(tmp_path):
    pts = tricky_points(2)
    with pytest.raises(IndexError):  # the meshio quirk that write_mesh works around
        meshio.write_points_cells(tmp_path / "raw.obj", pts, [("triangle", fan(30))])
    write_mesh(tmp_path / "ok.obj", pts, fan(30))
    assert np.array_equal(read_mesh(tmp_path / "ok.obj").points[:, :2], pts)


def test_write_rejects_bad_shapes(tmp_path):
    with pytest.raises(ValueError):
        write_mesh(tmp_path / "m.ply", np.zeros((4, 4)), fan(4))
    with pytest.raises(ValueError):
        write_mesh(tmp_path / "m.ply", np.zeros((4, 2)), np.zeros((2, 4), dtype=int))
    with pytest.raises(ValueError):
        write_mesh(tmp_path / "m.ply", np.zeros((4, 2)), fan(4), point_data={"u": np.zeros(3)})
    assert os.listdir(tmp_path) == []


@pytest.mark.parametrize("ext", [".ply", ".off", ".obj"])
def test_write_empty_triangles(tmp_path, ext):
    write_mesh(tmp_path / f"e{ext}", np.array([[0.0, 0.0], [1.0, 0.5], [0.25, 2.0]]), np.zeros((0, 3), dtype=np.int64))
    mesh = read_mesh(tmp_path / f"e{ext}")
    assert len(mesh.points) == 3 and mesh.triangles.shape == (0, 3) and mesh.triangles.dtype == np.int64


def test_write_empty_triangles_vtk_is_a_write_error(tmp_path):
    # meshio's VTK writer indexes the (empty) cell array: a WriteError, nothing left behind
    with pytest.raises(WriteError, match="cannot write vtk"):
        write_mesh(tmp_path / "e.vtk", np.zeros((3, 2)), np.zeros((0, 3), dtype=np.int64))
    assert os.listdir(tmp_path) == []


# ---------------------------------------------------------------------------
# Projection


def test_projection_kinds():
    assert project_to_plane(np.array([[0.0, 1.0], [2.0, 3.0]])).kind == "2d"
    assert project_to_plane(np.array([[0.0, 1.0, 0.0], [2.0, 3.0, 0.0]])).kind == "planar"
    assert project_to_plane(np.array([[0.0, 1.0, -2.5], [2.0, 3.0, -2.5]])).kind == "planar"
    assert project_to_plane(np.array([[0.0, 1.0, 0.0], [2.0, 3.0, -0.0]])).kind == "planar"
    assert project_to_plane(np.zeros((0, 3))).kind == "planar"
    assert project_to_plane(np.array([[0.0, 1.0, 0.0], [2.0, 3.0, 1e-300]])).kind == "height_field"
    assert project_to_plane(np.array([[0.0, 1.0, 0.0], [2.0, 3.0, np.nan]])).kind == "height_field"


def test_projection_is_a_contiguous_float64_copy():
    pts = np.asfortranarray(np.array([[1, 2, 3], [4, 5, 6], [7, 8, 9]], dtype=np.int32))
    proj = project_to_plane(pts)
    assert isinstance(proj, Projection)
    assert proj.xy.dtype == np.float64 and proj.xy.flags.c_contiguous and proj.xy.shape == (3, 2)
    assert proj.xy.tolist() == [[1, 2], [4, 5], [7, 8]]
    pts2 = np.array([[0.5, 0.25], [1.0, 2.0]])
    proj2 = project_to_plane(pts2)
    proj2.xy[0, 0] = 99.0
    assert pts2[0, 0] == 0.5
    with pytest.raises(AttributeError):
        proj2.kind = "2d"


@pytest.mark.parametrize("shape", [(3,), (3, 1), (3, 4), (2, 3, 2)])
def test_projection_rejects_bad_shapes(shape):
    with pytest.raises(ValueError):
        project_to_plane(np.zeros(shape))


# ---------------------------------------------------------------------------
# Examples

EXAMPLE_TABLE = {
    # name: (vertices, triangles, projection kind)
    "delaunay.obj": (150, 285, "planar"),
    "non_delaunay.ply": (150, 282, "planar"),
    "domain_with_hole.off": (133, 217, "planar"),
    "terrain.ply": (300, 583, "height_field"),
    "grid.obj": (121, 200, "planar"),
}


@pytest.mark.parametrize("name", sorted(EXAMPLE_TABLE))
def test_examples_read(name, capfd):
    n, m, kind = EXAMPLE_TABLE[name]
    mesh = read_mesh(EXAMPLES / name)
    assert mesh.points.shape == (n, 3) and mesh.triangles.shape == (m, 3)
    assert mesh.triangles.min() == 0 and mesh.triangles.max() == n - 1
    assert len(np.unique(mesh.triangles)) == n  # every vertex used
    assert project_to_plane(mesh.points).kind == kind
    assert mesh.ignored_cells == {} and mesh.lines.shape == (0, 2)
    raw = meshio.read(EXAMPLES / name)
    assert len(raw.points) == n and len(raw.get_cells_type("triangle")) == m
    assert capfd.readouterr() == ("", "")
    assert name in (EXAMPLES / "README.md").read_text()


def test_example_grid_is_exact_tenths():
    pts = read_mesh(EXAMPLES / "grid.obj").points
    expected = {(i / 10, j / 10) for i in range(11) for j in range(11)}
    assert {(x, y) for x, y in pts[:, :2].tolist()} == expected


def test_example_terrain_elevation_is_z():
    mesh = read_mesh(EXAMPLES / "terrain.ply")
    assert np.array_equal(mesh.point_data["elevation"], mesh.points[:, 2])
    assert b"binary_little_endian" in (EXAMPLES / "terrain.ply").read_bytes()[:40]


def test_examples_regenerate_identically(tmp_path):
    """The committed script rebuilds the committed files byte for byte."""
    pytest.importorskip("triangle")
    script = tmp_path / "make_examples.py"
    shutil.copy(EXAMPLES / "make_examples.py", script)
    subprocess.run([sys.executable, str(script)], check=True, capture_output=True, timeout=120)
    for name in EXAMPLE_TABLE:
        assert (tmp_path / name).read_bytes() == (EXAMPLES / name).read_bytes(), name


def test_staged_write_replaces_the_target_only_on_commit(tmp_path):
    from delcheck.errors import WriteError
    from delcheck.io import StagedWrite, read_mesh, write_mesh

    pts = np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]])
    tris = np.array([[0, 1, 2]])
    target = tmp_path / "out.ply"
    target.write_bytes(b"old")
    staged = write_mesh(target, pts, tris, commit=False)
    assert isinstance(staged, StagedWrite) and staged.path.parent == tmp_path and staged.path.exists()
    assert target.read_bytes() == b"old"  # untouched until the commit
    staged.commit()
    assert not staged.path.exists() and np.array_equal(read_mesh(target).points[:, :2], pts)
    staged.discard()  # a no-op after the commit
    assert target.exists()
    with pytest.raises(WriteError):
        staged.commit()
    # discarded (or left in a with block uncommitted): the temporary file goes, the target stays
    with write_mesh(target, pts[[1, 0, 2]], tris, commit=False) as other:
        assert other.path.exists()
    assert not other.path.exists() and np.array_equal(read_mesh(target).points[:, :2], pts)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out.ply"]
    # the usual call commits at once and returns nothing
    assert write_mesh(target, pts, tris) is None
    # a rename that fails removes the file
    doomed = write_mesh(tmp_path / "sub.ply", pts, tris, commit=False)
    doomed.target = tmp_path / "missing" / "sub.ply"
    with pytest.raises(WriteError, match="cannot write"):
        doomed.commit()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out.ply"]


@pytest.mark.parametrize("encoding", ["binary_big_endian", "binary_little_endian", "ascii"])
def test_a_count_the_file_cannot_hold_is_refused_before_meshio(tmp_path, encoding):
    """A layout left to meshio (two face lists) whose header declares 2**31 - 1 faces: meshio would loop over
    them (a fuzzed file took 12 GB); the count is refused from the file's size, as truncated."""
    body = bytes(9 * 12) if encoding != "ascii" else b"".join(b"%d 0 0\n" % i for i in range(9))
    header = (
        f"ply\nformat {encoding} 1.0\nelement vertex 9\nproperty float x\nproperty float y\nproperty float z\n"
        "element face 2147483647\nproperty list uchar int vertex_indices\nproperty list uchar int vertex_indices\n"
        "end_header\n"
    ).encode()
    path = tmp_path / "huge.ply"
    path.write_bytes(header + body + bytes(40))
    with pytest.raises(ReadError, match="declares more vertices or faces than the file holds"):
        read_mesh(path)
