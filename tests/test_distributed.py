"""delcheck.distributed: the report on a Dask cluster equals the in-memory one, field for field.

Every mesh is written as a directory of .npy files (and some as binary PLY)
and checked on one in-process LocalCluster with partitions of a few dozen
rows, so every shuffle crosses partitions. The reference is
:func:`delcheck.check.verify` / :func:`~delcheck.files.verify_file` (itself
tested against the Fraction oracle); a few cases also assert the oracle's
answer directly. One test runs the command line against a real
``dask scheduler`` and two ``dask worker`` processes.
"""

from __future__ import annotations

import json
import os
import socket
import subprocess
import sys
import time

import meshgen
import numpy as np
import oracle
import pytest

pytest.importorskip("distributed")

from delcheck.check import verify as verify_in_memory  # noqa: E402
from delcheck.distributed import verify  # noqa: E402
from delcheck.errors import UsageError  # noqa: E402
from delcheck.files import verify_file  # noqa: E402
from delcheck.formats.ply import write_binary  # noqa: E402
from delcheck.io import project_to_plane  # noqa: E402
from delcheck.quality import assess  # noqa: E402

SMALL = {
    "points_per_partition": 120,
    "triangles_per_partition": 160,
    "lines_per_partition": 7,
    "points_per_bucket": 200,
}


@pytest.fixture(scope="module")
def client():
    from distributed import Client, LocalCluster

    with (
        LocalCluster(n_workers=1, threads_per_worker=2, processes=False, dashboard_address=None) as cluster,
        Client(cluster) as c,
    ):
        yield c


def _without_seconds(report) -> dict:
    d = report.to_dict()
    d.pop("seconds")
    return d


def _npy(tmp_path, name, points, triangles, lines=None):
    d = tmp_path / name
    d.mkdir()
    np.save(d / "points.npy", np.asarray(points))
    np.save(d / "triangles.npy", np.asarray(triangles))
    if lines is not None:
        np.save(d / "lines.npy", np.asarray(lines))
    return d


def _same_as_in_memory(client, tmp_path, name, points, triangles, lines=None, quality=None, **options):
    """Check the mesh as .npy files on the cluster and in memory; return the distributed report."""
    d = _npy(tmp_path, name, points, triangles, lines)
    report = verify(d, client, **SMALL, **options, quality=quality)
    projection = project_to_plane(np.asarray(points, dtype=np.float64))
    expected = verify_in_memory(projection.xy, triangles, lines, projection=projection.kind, file=str(d), **options)
    if quality is not None and expected.valid:  # as delcheck.files.verify_file adds it
        expected.quality = assess(projection.xy, triangles, **quality)
    assert _without_seconds(report) == _without_seconds(expected)
    return report


def _cases():
    pts, tris = meshgen.random_delaunay(300, 1)
    flipped = meshgen.perturbed(pts, tris, 12, 2)
    hole_pts, hole_tris, _ = meshgen.square_with_hole()
    l_pts, l_tris, _ = meshgen.l_shape()
    grid_pts, grid_tris = meshgen.grid(9, 7, 0.1, seed=3)
    terrain_pts, terrain_tris = meshgen.terrain(200, 4)
    inside = np.vstack([pts, [[0.5, 0.5000001]]])  # unused, inside the hull
    outside = np.vstack([pts, [[2.0, 2.0]]])  # unused, outside it: the hull decides
    copy = np.vstack([pts, pts[[5, 17]]])  # unused copies of used points
    used_copy = pts.copy()
    used_copy[9] = used_copy[tris[0, 0]]  # two used vertices, one point
    nan = pts.copy()
    nan[[3, 250]] = np.nan
    clockwise = tris.copy()
    clockwise[::3] = clockwise[::3, ::-1]
    out_of_range = tris.copy()
    out_of_range[[4, 100], 1] = [300, -1]
    repeated = tris.copy()
    repeated[7, 2] = repeated[7, 0]
    collinear = np.vstack([pts, [[5.0, 5.0], [6.0, 6.0], [7.0, 7.0]]])
    flat = np.vstack([tris, [[300, 301, 302]]])
    doubled = np.vstack([tris, tris[[20]]])  # non-manifold and folded edges
    shifted = np.vstack([pts, pts + [0.5, 0.25]])
    overlapping = np.vstack([tris, tris + len(pts)])  # two copies that overlap: crossing boundaries
    fold = np.array([[0.0, 0.0], [1.0, 0.0], [0.5, 1.0], [0.5, 2.0]])
    fold_tris = np.array([[0, 1, 2], [0, 1, 3]])  # both left of 0 -> 1
    bowtie = np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [-1.0, 0.0], [0.0, -1.0]])
    bowtie_tris = np.array([[0, 1, 2], [0, 3, 4]])
    # Constraint lines: Triangle's constrained Delaunay triangulation, whose segments are not all Delaunay.
    cdt_pts, cdt_tris, cdt_segs = meshgen.square_with_segments(5, n=300)
    cdt_segs = np.asarray(cdt_segs, dtype=np.int64)
    failing = [tuple(r["edge"]) for r in verify_in_memory(pts, flipped).non_delaunay_edges]
    fixed_lines = np.array(failing[::2] + [tuple(e) for e in tris[::9, :2]])  # half the failing edges, and others
    # 300 is an unused copy of 5, so 300-x stands for the edge 5-x; 0-299 is no edge.
    neighbour = next(v for v in tris[(tris == 5).any(axis=1)].reshape(-1) if v != 5)
    copy_lines = np.vstack([tris[:20, :2], [[300, neighbour], [300, 5], [0, 299]]])
    bad_lines = np.vstack([tris[:5, :2], [[3, 3], [1, 400], [-1, 2]]])
    constrained = {"mode": "constrained"}
    collapsing = pts.copy()
    collapsing[tris[3, 1]] = collapsing[tris[3, 0]]  # the merge makes triangle 3 repeat a vertex
    nan_copy = np.vstack([nan, pts[[5]]])
    clockwise_copy = clockwise.copy()
    clockwise_copy[clockwise_copy == 17] = 301  # 301 repeats 17: merged back, named as given
    # Conforming: Triangle's conforming Delaunay output (pqD) passes; pq's obtuse boundary angles fail.
    notch = [(0.0, 0.0), (4.0, 0.0), (4.0, 1.0), (2.2, 1.1), (4.0, 3.0), (1.0, 3.2), (0.3, 1.4), (-1.0, 2.0)]
    notch_segs = [(i, (i + 1) % len(notch)) for i in range(len(notch))]
    pqd_pts, pqd_tris, pqd_segs = meshgen._pslg(notch, notch_segs, None, "pqDa0.01Q")
    pq_pts, pq_tris, pq_segs = meshgen._pslg(notch, notch_segs, None, "pqa0.01Q")
    conforming = {"mode": "conforming"}
    return {
        "valid": (pts, tris, {}),
        "non_delaunay": (pts, flipped, {}),
        "tolerance": (pts, flipped, {"tolerance_deg": 30.0}),
        "hole": (hole_pts, hole_tris, {}),
        "hole_constrained": (hole_pts, hole_tris, {"mode": "constrained"}),
        "l_shape": (l_pts, l_tris, {}),
        "grid_cocircular": (grid_pts, grid_tris, {}),
        "terrain": (terrain_pts, terrain_tris, {}),
        "unused_inside": (inside, tris, {}),
        "unused_outside": (outside, tris, {}),
        "unused_copies": (copy, tris, {}),
        "used_copies": (used_copy, tris, {}),
        "nan": (nan, tris, {}),
        "clockwise": (pts, clockwise, {}),
        "out_of_range": (pts, out_of_range, {}),
        "repeated_index": (pts, repeated, {}),
        "zero_area": (collinear, flat, {}),
        "doubled_triangle": (pts, doubled, {}),
        "folded": (fold, fold_tris, {}),
        "overlapping": (shifted, overlapping, {}),
        "pinch_vertex": (bowtie, bowtie_tris, {}),
        "no_triangles": (pts, np.zeros((0, 3), dtype=np.int64), {}),
        "cdt_segments": (cdt_pts, cdt_tris, {**constrained, "lines": cdt_segs}),
        "cdt_as_delaunay": (cdt_pts, cdt_tris, {"lines": cdt_segs}),  # lines are ignored
        "fixed_failing_edges": (pts, flipped, {**constrained, "lines": fixed_lines}),
        "fixed_failing_tolerance": (pts, flipped, {**constrained, "lines": fixed_lines, "tolerance_deg": 40.0}),
        "lines_to_copies_and_missing": (copy, tris, {**constrained, "lines": copy_lines}),
        "invalid_lines": (pts, tris, {**constrained, "lines": bad_lines}),
        "invalid_lines_and_nan": (nan, tris, {**constrained, "lines": bad_lines}),
        "invalid_lines_and_pinch": (used_copy, tris, {**constrained, "lines": bad_lines}),
        "invalid_lines_ignored": (pts, tris, {"lines": bad_lines}),
        "no_lines_constrained": (pts, flipped, {**constrained, "lines": np.zeros((0, 2), dtype=np.int32)}),
        "conforming_pqD": (pqd_pts, pqd_tris, {**conforming, "lines": np.asarray(pqd_segs)}),
        "conforming_pq": (pq_pts, pq_tris, {**conforming, "lines": np.asarray(pq_segs)}),
        "conforming_pq_tolerance": (
            pq_pts,
            pq_tris,
            {**conforming, "lines": np.asarray(pq_segs), "tolerance_deg": 5.0},
        ),
        "conforming_cdt_segments": (cdt_pts, cdt_tris, {**conforming, "lines": cdt_segs}),
        "conforming_hull": (pts, flipped, {**conforming, "tolerance_deg": 20.0}),
        "quality": (pts, tris, {"quality": {}}),
        "quality_gates_fail": (grid_pts, grid_tris, {"quality": {"min_angle_deg": 40.0, "max_radius_edge_ratio": 0.7}}),
        "quality_clockwise_merged": (
            copy,
            clockwise_copy,
            {"merge_duplicates": True, "quality": {"min_angle_deg": 25.0}},
        ),
        "quality_invalid": (nan, tris, {"quality": {"min_angle_deg": 20.0}}),
        "merge_nothing": (pts, flipped, {"merge_duplicates": True}),
        "merge_unused_copies": (copy, tris, {"merge_duplicates": True}),
        "merge_used_copies": (used_copy, tris, {"merge_duplicates": True}),
        "merge_with_lines": (copy, tris, {**constrained, "merge_duplicates": True, "lines": copy_lines}),
        "merge_collapses_a_triangle": (collapsing, tris, {"merge_duplicates": True}),
        "merge_and_nan": (nan_copy, tris, {"merge_duplicates": True}),
    }


CASES = _cases()


@pytest.mark.parametrize("name", sorted(CASES))
def test_report_equals_in_memory(client, tmp_path, name):
    points, triangles, options = CASES[name]
    _same_as_in_memory(client, tmp_path, name, points, triangles, **options)


def test_findings_are_what_the_oracle_says(client, tmp_path):
    pts, tris = meshgen.random_delaunay(300, 1)
    flipped = meshgen.perturbed(pts, tris, 12, 2)
    report = verify(_npy(tmp_path, "m", pts, flipped), client, **SMALL)
    rows = [(tuple(row["edge"]), tuple(row["opposite"])) for row in report.non_delaunay_edges]
    assert rows == oracle.non_delaunay_edges(pts, flipped) and len(rows) > 0
    assert report.cocircular_edges == oracle.cocircular_edges(pts, flipped)
    assert report.boundary_is_convex_hull == oracle.is_convex_hull_boundary(pts, flipped)
    outside = np.vstack([pts, [[2.0, 2.0]]])
    report = verify(_npy(tmp_path, "o", outside, tris), client, **SMALL)
    assert report.unused_points == oracle.unused_points(outside, tris) == [300]
    assert not report.boundary_is_convex_hull and report.exit_code == 1
    assert {f.code for f in report.findings} == {"unused_points", "boundary_not_convex_hull"}


def test_binary_ply_equals_verify_file(client, tmp_path):
    pts, tris = meshgen.terrain(400, 5)
    tris = meshgen.perturbed(pts[:, :2], tris, 6, 1)
    for order in ("<", ">"):
        path = tmp_path / f"t{order == '<'}.ply"
        write_binary(path, pts, tris.astype(np.int32), {"h": np.arange(len(pts), dtype=np.float32)})
        if order == ">":  # the same mesh, big-endian
            data = path.read_bytes()
            head, _, body = data.partition(b"end_header\n")
            n, m = len(pts), len(tris)
            vertex = np.dtype([("x", "<f8"), ("y", "<f8"), ("z", "<f8"), ("h", "<f4")])
            face = np.dtype([("n", "u1"), ("v", "<i4", (3,))])
            v = np.frombuffer(body, vertex, n).astype(vertex.newbyteorder(">"))
            f = np.frombuffer(body, face, m, offset=n * vertex.itemsize).astype(face.newbyteorder(">"))
            head = head.replace(b"binary_little_endian", b"binary_big_endian")
            path.write_bytes(head + b"end_header\n" + v.tobytes() + f.tobytes())
        report = verify(path, client, **SMALL)
        assert _without_seconds(report) == _without_seconds(verify_file(path))
        assert report.projection == "height_field" and report.non_delaunay_edges


def test_ply_with_other_faces_is_refused(client, tmp_path):
    import meshio

    pts = np.array([[0.0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [2, 0, 0]])
    path = tmp_path / "quad.ply"
    meshio.write(path, meshio.Mesh(pts, [("triangle", [[1, 4, 2]]), ("quad", [[0, 1, 2, 3]])]), binary=True)
    with pytest.raises(UsageError, match="does not have 3 vertices"):
        verify(path, client, **SMALL)
    ascii_path = tmp_path / "ascii.ply"
    meshgen.write(ascii_path, pts[:3], [[0, 1, 2]], "ply_ascii")
    with pytest.raises(UsageError, match="ASCII"):
        verify(ascii_path, client)


def test_cli_without_the_extra_names_it(tmp_path):
    """Without dask installed: one stderr line naming the extra, exit 2 (dask hidden from the child)."""
    hide = tmp_path / "hide"
    hide.mkdir()
    for name in ("dask", "distributed"):
        (hide / name).mkdir()
        (hide / name / "__init__.py").write_text("raise ImportError('hidden by the test')\n")
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(hide), os.environ.get("PYTHONPATH", "")])}
    result = subprocess.run(
        [sys.executable, "-m", "delcheck", "verify", "--workers", "2", "x.ply"],
        capture_output=True,
        text=True,
        env=env,
        cwd=tmp_path,
    )
    assert result.returncode == 2 and result.stdout == ""
    assert result.stderr.strip().count("\n") == 0 and "pip install 'delcheck[dask]'" in result.stderr


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _dask_command(name: str) -> list[str]:
    exe = os.path.join(os.path.dirname(sys.executable), "dask")
    return [exe, name] if os.path.exists(exe) else [sys.executable, "-m", "distributed.cli.dask_" + name]


def test_real_cluster_from_the_command_line(tmp_path):
    """A real scheduler and two worker processes with a memory limit; the CLI's JSON equals verify_file's."""
    pts, tris = meshgen.random_delaunay(3000, 11)
    tris = meshgen.perturbed(pts, tris, 25, 3)
    path = tmp_path / "mesh.ply"
    write_binary(path, np.c_[pts, np.zeros(len(pts))], tris.astype(np.int32), {})
    port = _free_port()
    address = f"tcp://127.0.0.1:{port}"
    log = open(tmp_path / "cluster.log", "w")  # noqa: SIM115 - closed in finally
    common = {"stdout": log, "stderr": subprocess.STDOUT, "cwd": tmp_path}
    processes = [
        subprocess.Popen(
            _dask_command("scheduler") + ["--host", "127.0.0.1", "--port", str(port), "--dashboard-address", ":0"],
            **common,
        )
    ]
    try:
        for _ in range(2):
            processes.append(
                subprocess.Popen(
                    _dask_command("worker")
                    + [address, "--nthreads", "1", "--memory-limit", "500MB", "--no-dashboard", "--no-nanny"],
                    **common,
                )
            )
        from distributed import Client

        with Client(address, timeout="30s") as c:
            c.wait_for_workers(2, timeout=60)
            assert len(c.scheduler_info()["workers"]) == 2
        result = subprocess.run(
            [sys.executable, "-m", "delcheck", "verify", "--scheduler", address, "--format", "json", str(path)],
            capture_output=True,
            text=True,
            timeout=120,
        )
        assert result.returncode == 1, result.stderr
        got = json.loads(result.stdout)
        expected = verify_file(str(path)).to_dict()
        got.pop("seconds"), expected.pop("seconds")
        assert got == expected
        assert got["non_delaunay_edges"]
    finally:
        for p in processes[::-1]:
            p.terminate()
        deadline = time.monotonic() + 20
        for p in processes:
            try:
                p.wait(timeout=max(0.1, deadline - time.monotonic()))
            except subprocess.TimeoutExpired:
                p.kill()
                p.wait()
        log.close()


def test_cli_usage_errors(tmp_path):
    from click.testing import CliRunner

    from delcheck.cli import main

    path = tmp_path / "m.ply"
    write_binary(path, np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0]]), np.array([[0, 1, 2]], dtype=np.int32), {})
    for args in (
        ["--memory-limit", "2GB", str(path)],
        ["--scheduler", "tcp://127.0.0.1:1", "--workers", "2", str(path)],
        ["--workers", "1", "--method", "paper", str(path)],
        ["--workers", "1", "--memory-limit", "lots", str(path)],
    ):
        result = CliRunner().invoke(main, ["verify", *args])
        assert result.exit_code == 2, (args, result.output)


def test_cli_local_cluster(tmp_path):
    """--workers N --memory-limit: a LocalCluster of worker processes; the JSON equals verify_file's."""
    pts, tris = meshgen.random_delaunay(500, 12)
    path = tmp_path / "mesh.ply"
    write_binary(path, np.c_[pts, np.zeros(len(pts))], tris.astype(np.int32), {})
    result = subprocess.run(
        [sys.executable, "-m", "delcheck", "verify", "--workers", "1", "--memory-limit", "400MB", "--format", "json"]
        + [str(path)],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert result.returncode == 0, result.stderr
    got, expected = json.loads(result.stdout), verify_file(str(path)).to_dict()
    got.pop("seconds"), expected.pop("seconds")
    assert got == expected
    # The options the cluster takes besides: the conforming check, the merge, a quality gate.
    options = ["--conforming", "--merge-duplicates", "--min-angle", "20"]
    result = subprocess.run(
        [sys.executable, "-m", "delcheck", "verify", "--workers", "1", "--format", "json", *options, str(path)],
        capture_output=True,
        text=True,
        timeout=120,
    )
    expected = verify_file(str(path), mode="conforming", merge_duplicates=True, quality={"min_angle_deg": 20.0})
    assert result.returncode == expected.exit_code == 1, result.stderr
    got, expected = json.loads(result.stdout), expected.to_dict()
    got.pop("seconds"), expected.pop("seconds")
    assert got == expected and got["non_gabriel_boundary_edges"] and got["quality"]["gates"]["failing_triangles"]


def test_unreadable_inputs_are_read_errors(tmp_path):
    from delcheck.distributed import open_source
    from delcheck.errors import ReadError

    pts, tris = meshgen.random_delaunay(50, 3)
    path = tmp_path / "m.ply"
    write_binary(path, np.c_[pts, np.zeros(len(pts))], tris.astype(np.int32), {})
    path.write_bytes(path.read_bytes()[:-5])  # the last face cut short
    with pytest.raises(ReadError, match="truncated"):
        open_source(path)
    bad = _npy(tmp_path, "bad", pts[:, :1], tris)
    with pytest.raises(ReadError, match=r"shape \(n, 2\)"):
        open_source(bad)
    with pytest.raises(ReadError, match="points.npy and triangles.npy"):
        open_source(tmp_path)
    with pytest.raises(ReadError, match="no such file"):
        open_source(tmp_path / "missing.ply")
    (tmp_path / "m.obj").write_text("v 0 0 0\n")
    with pytest.raises(UsageError, match="read by ranges"):
        open_source(tmp_path / "m.obj")


# ---------------------------------------------------------------------------
# fsspec file systems: the workers read every range through the URL's file system.


def _upload(fs, root: str, local_dir) -> None:
    for f in sorted(os.listdir(local_dir)):
        fs.pipe_file(f"{root}/{f}", (local_dir / f).read_bytes())


def test_memory_and_file_urls_equal_the_local_path(client, tmp_path):
    """memory:// (no local file at all) and file:// give the local path's report, but the file field."""
    import fsspec

    pts, tris = meshgen.random_delaunay(400, 8)
    flipped = meshgen.perturbed(pts, tris, 10, 4)
    lines = np.array([tuple(r["edge"]) for r in verify_in_memory(pts, flipped).non_delaunay_edges][::2])
    local = _npy(tmp_path, "m", np.asfortranarray(pts), np.asfortranarray(flipped), lines)
    ply = tmp_path / "m.ply"
    write_binary(ply, np.c_[pts, np.zeros(len(pts))], flipped.astype(np.int32), {})
    memory = fsspec.filesystem("memory")
    _upload(memory, "/delcheck-test/m", local)
    memory.pipe_file("/delcheck-test/m.ply", ply.read_bytes())
    try:
        for mode in ("delaunay", "constrained"):
            expected = _without_seconds(verify(local, client, mode=mode, **SMALL))
            assert expected.pop("file") == str(local) and expected["non_delaunay_edges"]
            assert expected["constrained_edges"] == (len(lines) if mode == "constrained" else 0)
            for url in ("memory://delcheck-test/m", local.as_uri()):
                got = _without_seconds(verify(url, client, mode=mode, **SMALL))
                assert got.pop("file") == url and got == expected
        expected = _without_seconds(verify_file(ply))
        got = _without_seconds(verify("memory://delcheck-test/m.ply", client, **SMALL))
        assert got.pop("file") == "memory://delcheck-test/m.ply" and expected.pop("file") == str(ply)
        assert got == expected
    finally:
        memory.rm("/delcheck-test", recursive=True)


def _recording_fs():
    """A memory file system (registered as ``delcheck-recording://``) that logs each range read and its thread."""
    import io
    import threading

    import fsspec
    from fsspec.implementations.memory import MemoryFileSystem

    class CountingFile(io.BytesIO):
        def read(self, size=-1):
            data = super().read(size)
            RecordingFileSystem.opened.append((len(data), threading.current_thread().name))
            return data

        def readline(self, size=-1):
            data = super().readline(size)
            RecordingFileSystem.opened.append((len(data), threading.current_thread().name))
            return data

        def readinto(self, buffer):
            count = super().readinto(buffer)
            RecordingFileSystem.opened.append((count, threading.current_thread().name))
            return count

    class RecordingFileSystem(MemoryFileSystem):
        protocol = "delcheck-recording"
        reads: list = []  # (path, start, end, thread) of each range read
        opened: list = []  # (bytes, thread) of each read through an open file

        @classmethod
        def _strip_protocol(cls, path):
            return MemoryFileSystem._strip_protocol(path.removeprefix("delcheck-recording://"))

        def cat_file(self, path, start=None, end=None, **kwargs):
            self.reads.append((path, start, end, threading.current_thread().name))
            return super().cat_file(path, start=start, end=end, **kwargs)

        def _open(self, path, mode="rb", **kwargs):
            if mode != "rb":
                return super()._open(path, mode, **kwargs)
            return CountingFile(self.store[self._strip_protocol(path)].getvalue())

        def __reduce__(self):  # the in-process workers get the same (registered) file system
            return fsspec.filesystem, ("delcheck-recording",)

    fsspec.register_implementation("delcheck-recording", RecordingFileSystem, clobber=True)
    return fsspec.filesystem("delcheck-recording")


def test_workers_read_ranges_and_the_client_only_headers(client, tmp_path):
    """Every read is a byte range of at most one partition, made by a worker; the client reads the header only."""
    import threading

    fs = _recording_fs()
    pts, tris = meshgen.random_delaunay(6000, 9)
    ply = tmp_path / "m.ply"
    write_binary(ply, np.c_[pts, np.zeros(len(pts))], tris.astype(np.int32), {})
    fs.pipe_file("/rec/m.ply", ply.read_bytes())
    size = ply.stat().st_size
    try:
        report = verify("delcheck-recording://rec/m.ply", client, **SMALL)
        assert {**_without_seconds(report), "file": None} == {**_without_seconds(verify_file(ply)), "file": None}
        reads = fs.reads
        assert reads and all(start is not None and end is not None for _, start, end, _ in reads)
        biggest = max(SMALL["points_per_partition"] * 24, SMALL["triangles_per_partition"] * 13)
        assert max(end - start for _, start, end, _ in reads) <= biggest < size / 4
        assert threading.current_thread().name not in {name for *_, name in reads}  # worker threads read them
        header = ply.read_bytes().index(b"end_header\n") + len(b"end_header\n")
        # The client reads the header, through a buffer of at most one header block (64 KiB).
        assert header <= sum(b for b, _ in fs.opened) <= header + (1 << 16) < size / 4
        assert {name for _, name in fs.opened} == {threading.current_thread().name}
    finally:
        fs.rm("/rec", recursive=True)


def test_bad_urls_and_truncated_arrays(client, tmp_path):
    from delcheck.distributed import open_source
    from delcheck.errors import ReadError

    with pytest.raises(UsageError, match="cannot open"):
        open_source("nosuchprotocol://bucket/m.ply")
    with pytest.raises(ReadError, match="no such file"):
        open_source("memory://delcheck-test/none.ply")
    pts, tris = meshgen.random_delaunay(50, 3)
    d = _npy(tmp_path, "t", pts, tris, tris[:4, :2])
    data = (d / "triangles.npy").read_bytes()
    (d / "triangles.npy").write_bytes(data[:-8])
    with pytest.raises(ReadError, match="more rows than the file holds"):
        open_source(d)
    (d / "triangles.npy").write_bytes(data)
    np.save(d / "lines.npy", np.zeros((3, 2)))
    with pytest.raises(ReadError, match="lines.npy"):
        open_source(d)


def test_no_points_is_the_in_memory_read_error(client, tmp_path):
    from delcheck.errors import ReadError

    d = _npy(tmp_path, "empty", np.zeros((0, 2)), np.zeros((0, 3), dtype=np.int64))
    with pytest.raises(ReadError, match="no points") as in_memory:
        verify_file(d)
    with pytest.raises(ReadError, match="no points") as distributed:
        verify(d, client)
    assert str(in_memory.value) == str(distributed.value)


def test_a_cluster_that_fails_is_a_cluster_error(client, tmp_path):
    """Dask's own failures (here a comm closed under a worker's read) end the run with ClusterError, exit 2."""
    import fsspec
    from distributed.comm.core import CommClosedError
    from fsspec.implementations.memory import MemoryFileSystem

    from delcheck.errors import EXIT_USAGE, ClusterError

    class FailingFileSystem(MemoryFileSystem):
        protocol = "delcheck-failing"

        @classmethod
        def _strip_protocol(cls, path):
            return MemoryFileSystem._strip_protocol(path.removeprefix("delcheck-failing://"))

        def cat_file(self, path, start=None, end=None, **kwargs):
            raise CommClosedError("the worker's connection closed")

        def __reduce__(self):
            return fsspec.filesystem, ("delcheck-failing",)

    fsspec.register_implementation("delcheck-failing", FailingFileSystem, clobber=True)
    pts, tris = meshgen.random_delaunay(50, 3)
    ply = tmp_path / "m.ply"
    write_binary(ply, np.c_[pts, np.zeros(len(pts))], tris.astype(np.int32), {})
    fs = fsspec.filesystem("delcheck-failing")
    fs.pipe_file("/fail/m.ply", ply.read_bytes())
    try:
        with pytest.raises(ClusterError, match="did not finish .*CommClosedError") as failed:
            verify("delcheck-failing://fail/m.ply", client, **SMALL)
        assert failed.value.exit_code == EXIT_USAGE
    finally:
        fs.rm("/fail", recursive=True)


def test_a_ply_with_line_cells_is_refused_by_its_size(client, tmp_path):
    """2-vertex faces (line cells) make the file shorter than its triangles: one message naming both causes."""
    import meshio

    from delcheck.errors import ReadError

    pts, tris = meshgen.random_delaunay(40, 2)
    path = tmp_path / "lines.ply"
    cells = [("triangle", tris), ("line", tris[:5, :2])]
    meshio.write(path, meshio.Mesh(np.c_[pts, np.zeros(len(pts))], cells), binary=True)
    assert verify_file(path, mode="constrained").constrained_edges > 0  # in memory: read, its lines fixed
    with pytest.raises(ReadError, match="truncated, or faces that are not all triangles"):
        verify(path, client, **SMALL)
