"""`delcheck repair`: the CLI contract, what is kept, and safety of the files."""

import json
import os
from pathlib import Path

import meshgen
import meshio
import numpy as np
import oracle
import pytest
from click.testing import CliRunner

from delcheck.cli import main


def run(*args):
    result = CliRunner().invoke(main, list(map(str, args)), catch_exceptions=False)
    return result.exit_code, result.stdout, result.stderr


def snapshot(path):
    return path.read_bytes(), os.stat(path).st_mtime_ns


def test_repair_flipped_mesh_to_the_exact_delaunay_triangulation(tmp_path):
    pts, tris = meshgen.random_delaunay(200, seed=11)
    bad = meshgen.perturbed(pts, tris, 30, seed=11)
    src = meshgen.write(tmp_path / "in.ply", pts, bad, "ply")
    before = snapshot(src)
    out = tmp_path / "out.ply"
    code, stdout, stderr = run("repair", "--format", "json", src, out)
    assert code == 0 and stderr == ""
    doc = json.loads(stdout)
    assert doc["flips"] >= 1 and doc["inserted_points"] == 0 and doc["delaunay"] is True
    assert snapshot(src) == before  # the input is untouched
    result = meshio.read(out)
    assert np.array_equal(result.points[:, :2], pts)  # every point, in order, bit for bit
    new = result.cells_dict["triangle"]
    assert oracle.is_delaunay(pts, new)
    # General position: the Delaunay triangulation is unique; compare with Triangle's.
    reference = meshgen.triangle_delaunay(pts)[1]
    assert {tuple(sorted(t)) for t in new.tolist()} == {tuple(sorted(t)) for t in reference.tolist()}
    # Idempotent: repairing the output changes nothing.
    code, stdout, _ = run("repair", "--format", "json", out, tmp_path / "again.ply")
    assert code == 0 and json.loads(stdout)["flips"] == 0
    assert np.array_equal(meshio.read(tmp_path / "again.ply").cells_dict["triangle"], new)


def test_terrain_keeps_z_and_point_data(tmp_path):
    pts, tris = meshgen.terrain(120, seed=5)
    bad = meshgen.perturbed(pts[:, :2], tris, 10, seed=5)
    src = tmp_path / "tin.vtk"
    height = pts[:, 2] * 2.0
    meshio.write(
        src,
        meshio.Mesh(
            pts,
            [("triangle", bad)],
            point_data={"height": height},
            cell_data={"region": [np.arange(len(bad), dtype=np.int64)]},
        ),
    )
    out = tmp_path / "tin_out.vtk"
    code, stdout, _ = run("repair", "--format", "json", src, out)
    assert code == 0
    doc = json.loads(stdout)
    assert doc["projection"] == "height_field"
    result = meshio.read(out)
    assert np.array_equal(result.points, pts)
    assert np.array_equal(result.point_data["height"], height)
    region = result.cell_data["region"][0]
    new = result.cells_dict["triangle"]
    assert oracle.is_delaunay(pts[:, :2], new)
    # Unchanged triangles keep their data; new ones get -1.
    original = {tuple(t): i for i, t in enumerate(bad.tolist())}
    for t, r in zip(new.tolist(), region.tolist()):
        assert r == original.get(tuple(t), -1)
    assert (region == -1).sum() == len(new) - doc["unchanged_triangles"]


def test_non_convex_domain_is_filled_and_constrained_keeps_it(tmp_path):
    pts, tris, segments = meshgen.square_with_hole()
    src = meshgen.write(tmp_path / "hole.ply", pts, tris, "ply")
    code, stdout, _ = run("repair", "--format", "json", src, tmp_path / "filled.ply")
    assert code == 0 and json.loads(stdout)["triangles_added"] > 0
    filled = meshio.read(tmp_path / "filled.ply").cells_dict["triangle"]
    assert oracle.is_delaunay(pts, filled) and oracle.is_convex_hull_boundary(pts, filled)
    code, stdout, _ = run("repair", "--format", "json", "--constrained", src, tmp_path / "cdt.ply")
    doc = json.loads(stdout)
    assert code == 0 and doc["flips"] == 0  # Triangle's CDT is already constrained Delaunay
    assert np.array_equal(meshio.read(tmp_path / "cdt.ply").cells_dict["triangle"], tris)


def test_bare_point_set_is_triangulated(tmp_path):
    pts = np.random.default_rng(8).random((100, 2))
    src = tmp_path / "points.vtk"
    meshio.write(src, meshio.Mesh(np.column_stack([pts, np.zeros(100)]), [("vertex", np.arange(100)[:, None])]))
    code, stdout, _ = run("repair", "--format", "json", src, tmp_path / "dt.ply")
    assert code == 0 and json.loads(stdout)["rebuilt"] is True
    assert oracle.is_delaunay(pts, meshio.read(tmp_path / "dt.ply").cells_dict["triangle"])


def test_refuses_to_overwrite_the_input_without_in_place(tmp_path):
    pts, tris = meshgen.random_delaunay(50, seed=1)
    src = meshgen.write(tmp_path / "m.ply", pts, meshgen.perturbed(pts, tris, 5, seed=1), "ply")
    before = snapshot(src)
    code, stdout, stderr = run("repair", src, src)
    assert code == 2 and "--in-place" in stderr and stdout == ""
    assert snapshot(src) == before
    code, _, _ = run("repair", "--in-place", src)
    assert code == 0 and snapshot(src)[0] != before[0]
    assert oracle.is_delaunay(pts, meshio.read(src).cells_dict["triangle"])


def test_json_is_the_report_of_repair_file_field_for_field(tmp_path):
    """``--format json`` is :meth:`RepairReport.to_dict`: the same fields, in the same order, as the library's."""
    from delcheck import repair_file

    pts, tris = meshgen.random_delaunay(60, seed=4)
    src = meshgen.write(tmp_path / "in.ply", pts, meshgen.perturbed(pts, tris, 6, seed=4), "ply")
    code, stdout, _ = run("repair", "--format", "json", src, tmp_path / "cli.ply")
    doc = json.loads(stdout)
    assert code == 0 and list(doc) == [
        "file",
        "points",
        "input_triangles",
        "projection",
        "mode",
        "triangles",
        "flips",
        "inserted_points",
        "triangles_added",
        "edges_changed",
        "unchanged_triangles",
        "unused_points",
        "rebuilt",
        "rebuild_reason",
        "seconds",
        "engine",
        "delaunay",
        "findings",
        "output",
        "dry_run",
    ]
    report = repair_file(src, tmp_path / "lib.ply")
    lib = json.loads(json.dumps(report.to_dict()))
    assert list(lib) == list(doc)
    assert {k: v for k, v in lib.items() if k not in ("seconds", "output")} == {
        k: v for k, v in doc.items() if k not in ("seconds", "output")
    }
    assert (doc["output"], lib["output"], doc["file"]) == (
        str(tmp_path / "cli.ply"),
        str(tmp_path / "lib.ply"),
        str(src),
    )
    assert report.result.flips == doc["flips"] > 0 and not report.dry_run


def test_dry_run_writes_nothing(tmp_path):
    pts, tris = meshgen.random_delaunay(50, seed=2)
    src = meshgen.write(tmp_path / "m.obj", pts, meshgen.perturbed(pts, tris, 5, seed=2), "obj")
    out = tmp_path / "out.obj"
    code, stdout, _ = run("repair", "--dry-run", "--format", "json", src, out)
    doc = json.loads(stdout)
    assert code == 0 and doc["dry_run"] is True and doc["flips"] >= 1 and doc["output"] is None
    assert not out.exists()


def test_invalid_input_exits_3_and_writes_nothing(tmp_path):
    pts = np.array([[0.0, 0.0], [2.0, 0.0], [1.0, 1.0], [1.0, 2.0]])
    src = meshgen.write(tmp_path / "fold.off", pts, np.array([[0, 1, 2], [0, 1, 3]]), "off")
    out = tmp_path / "out.off"
    code, stdout, stderr = run("repair", src, out)
    assert code == 3 and stdout == "" and "folded_edges" in stderr and not out.exists()
    assert stderr.count("\n") == 1
    code, stdout, _ = run("repair", "--rebuild", "--format", "json", src, out)
    assert code == 0 and json.loads(stdout)["rebuilt"] is True and out.exists()


@pytest.mark.parametrize("threads", ["0", "2"])
def test_failed_self_check_exits_4_and_writes_nothing(tmp_path, monkeypatch, threads):
    """A wrong result (here: made wrong on purpose) is caught by the self-check, on either path."""
    import dataclasses

    import delcheck.engine as dispatch
    from delcheck._repair import driver

    pts, tris = meshgen.random_delaunay(200, seed=12)
    src = meshgen.write(tmp_path / "in.ply", pts, meshgen.perturbed(pts, tris, 30, seed=12), "ply")
    broken = meshgen.perturbed(pts, tris, 1, seed=5)  # Delaunay but for one edge
    real = driver.repair_in_place
    monkeypatch.setattr(driver, "repair_in_place", lambda *a, **k: dataclasses.replace(real(*a, **k), triangles=broken))
    monkeypatch.setattr(dispatch, "COMPILED_MIN_TRIANGLES", 0)  # the large meshes' check
    monkeypatch.setattr(dispatch, "REPAIR_LARGE_TRIANGLES", 0)
    monkeypatch.setenv("DELCHECK_THREADS", threads)
    code, stdout, stderr = run("repair", src, tmp_path / "out.ply")
    assert code == 4 and stdout == "" and "not Delaunay" in stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == ["in.ply"]


def test_unreadable_input_and_unwritable_output_exit_2(tmp_path):
    bad = tmp_path / "bad.ply"
    bad.write_bytes(b"ply\nformat ascii 1.0\nelement vertex 5\n")
    code, stdout, stderr = run("repair", bad, tmp_path / "o.ply")
    assert code == 2 and stdout == "" and str(bad) in stderr and not (tmp_path / "o.ply").exists()
    pts, tris = meshgen.random_delaunay(30, seed=3)
    src = meshgen.write(tmp_path / "m.ply", pts, tris, "ply")
    code, _, stderr = run("repair", src, tmp_path / "no" / "such" / "dir" / "o.ply")
    assert code == 2 and "directory does not exist" in stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bad.ply", "m.ply"]  # no temporary left behind


def test_missing_out_is_a_usage_error(tmp_path):
    pts, tris = meshgen.random_delaunay(30, seed=3)
    src = meshgen.write(tmp_path / "m.ply", pts, tris, "ply")
    code, _, stderr = run("repair", src)
    assert code == 2 and "OUT" in stderr


@pytest.mark.parametrize("fmt,ext", [("obj", "obj"), ("ply", "ply"), ("off", "off")])
def test_2d_points_write_safely_in_obj_ply_off(tmp_path, fmt, ext):
    pts, tris = meshgen.random_delaunay(40, seed=4)
    src = tmp_path / "m2d.vtk"
    meshio.write(src, meshio.Mesh(pts, [("triangle", meshgen.perturbed(pts, tris, 4, seed=4))]))
    out = tmp_path / f"out.{ext}"
    code, _, stderr = run("repair", src, out)
    assert code == 0, stderr
    result = meshio.read(out)
    assert np.array_equal(result.points[:, :2], pts)
    assert oracle.is_delaunay(pts, result.cells_dict["triangle"])


@pytest.fixture(scope="module")
def big_point_set(tmp_path_factory):
    """A bare point set large enough that building its triangulation takes a while."""
    pts = np.random.default_rng(12).random((300_000, 3))
    path = tmp_path_factory.mktemp("big") / "in.ply"
    meshio.write(path, meshio.Mesh(pts, []), binary=True)
    return path


def _wait_for_sigterm_handler(proc, timeout=60.0):
    """Wait until ``proc`` catches SIGTERM (delcheck's entry() installed its handler; Linux's /proc)."""
    import signal
    import time

    status = Path(f"/proc/{proc.pid}/status")
    if not status.exists():  # no /proc: give the interpreter time to start instead
        time.sleep(1.0)
        return
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline and proc.poll() is None:
        try:
            lines = status.read_text().splitlines()
        except FileNotFoundError:  # it has just exited: the test sees how
            return
        caught = next((line.split()[1] for line in lines if line.startswith("SigCgt:")), "0")
        if int(caught, 16) >> (signal.SIGTERM - 1) & 1:
            return
        time.sleep(0.005)
    raise AssertionError("delcheck never installed its SIGTERM handler")


@pytest.mark.parametrize("signame", ["SIGINT", "SIGTERM"])
@pytest.mark.parametrize("delay", [0.4, 1.0, 1.5])
def test_interrupted_repair_leaves_no_partial_output(tmp_path, big_point_set, signame, delay):
    import shutil
    import signal
    import subprocess
    import sys
    import time

    src = tmp_path / "in.ply"
    shutil.copy(big_point_set, src)
    before = snapshot(src)
    out = tmp_path / "out.ply"
    import paused

    proc = subprocess.Popen(
        [sys.executable, "-m", "delcheck", "repair", str(src), str(out)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        preexec_fn=paused.sigint_as_on_a_terminal,
    )
    _wait_for_sigterm_handler(proc)  # the delay counts from there, not from a loaded machine's start-up
    time.sleep(delay)
    proc.send_signal(getattr(signal, signame))
    stdout, stderr = proc.communicate(timeout=120)
    assert "Traceback" not in stderr
    assert snapshot(src) == before
    names = sorted(p.name for p in tmp_path.iterdir())
    assert names in (["in.ply"], ["in.ply", "out.ply"])  # never a temporary or partial file
    # The documented codes only: 130, or 0 when the run had finished (the signals are ignored from there).
    if proc.returncode == 130:
        assert stderr.split() == ["delcheck:", "interrupted"]
    else:
        assert proc.returncode == 0, (proc.returncode, stderr)
    if "out.ply" in names:  # then it is complete
        assert len(meshio.read(out).points) == 300_000 and len(meshio.read(out).cells_dict["triangle"]) > 590_000


@pytest.mark.parametrize("signame", ["SIGINT", "SIGTERM"])
def test_interrupt_during_the_write(tmp_path, signame):
    """A signal while OUT is being written (the writer slowed and paused half-way, in a subprocess).

    While the half-written file is on disk it is a temporary file beside OUT,
    and OUT does not exist. The signal is held until the repair returns
    (README: exit 130, honoured when the running repair returns), so the file
    is completed and renamed: OUT is then whole, no temporary file is left.
    """
    import signal

    import paused

    work = tmp_path / "work"
    work.mkdir()
    pts, tris = meshgen.random_delaunay(200, seed=21)
    src = meshgen.write(work / "in.ply", pts, meshgen.perturbed(pts, tris, 20, seed=21), "ply")
    before = snapshot(src)
    out = work / "out.ply"
    proc = paused.start("write", ["repair", src, out], tmp_path)
    writing = Path(proc.wait_ready())
    assert writing.parent == work and writing.name.startswith(".out.ply.") and writing != out
    assert writing.exists() and not out.exists()  # half a file, under a temporary name only
    assert sorted(p.name for p in work.iterdir()) == sorted(["in.ply", writing.name])
    proc.proc.send_signal(getattr(signal, signame))
    code, stdout, stderr = proc.resume()
    assert code == 130 and stdout == "" and stderr.strip().endswith("interrupted"), (code, stderr)
    assert stderr.split() == ["delcheck:", "interrupted"]  # (after click's newline, which ends a ^C on a terminal)
    assert snapshot(src) == before
    assert sorted(p.name for p in work.iterdir()) == ["in.ply", "out.ply"]  # no temporary left
    result = meshio.read(out)  # whole: every point, and the exact Delaunay triangulation
    assert np.array_equal(result.points[:, :2], pts)
    assert oracle.is_delaunay(pts, result.cells_dict["triangle"])


def test_gmsh22_input_written_in_the_format_of_out(tmp_path):
    src = "tests/fixtures/fuzz/repair_gmsh22_any_extension.msh"
    for ext in ("obj", "ply", "vtk"):
        out = tmp_path / f"out.{ext}"
        assert run("repair", src, out)[0] == 0
        assert run("verify", out)[0] == 0


# --------------------------------------------------------------------------
# options, one test each


def test_input_format_overrides_the_extension(tmp_path):
    pts, tris = meshgen.random_delaunay(60, seed=31)
    flipped = meshgen.perturbed(pts, tris, 6, seed=31)
    src = tmp_path / "mesh.xyz"  # an OBJ file under an extension no reader claims
    meshgen.write(tmp_path / "mesh.obj", pts, flipped, "obj").rename(src)
    code, stdout, stderr = run("verify", src)
    assert code == 2 and stdout == "" and str(src) in stderr
    code, stdout, _ = run("verify", "--format", "json", "--input-format", "obj", src)
    assert code == 1
    doc = json.loads(stdout)
    assert sorted((tuple(d["edge"]), tuple(d["opposite"])) for d in doc["non_delaunay_edges"]) == sorted(
        oracle.non_delaunay_edges(pts, flipped)
    )
    out = tmp_path / "out.ply"
    code, _, stderr = run("repair", "--input-format", "obj", src, out)
    assert code == 0, stderr
    assert oracle.is_delaunay(pts, meshio.read(out).cells_dict["triangle"])
    code, _, _ = run("star", "--input-format", "obj", src, 0)
    assert code == (1 if any(0 in e for e, _ in oracle.non_delaunay_edges(pts, flipped)) else 0)


def test_mesh_format_overrides_the_extension_of_out(tmp_path):
    pts, tris = meshgen.random_delaunay(60, seed=32)
    src = meshgen.write(tmp_path / "in.ply", pts, meshgen.perturbed(pts, tris, 6, seed=32), "ply")
    out = tmp_path / "out.xyz"  # an extension no writer claims
    code, stdout, stderr = run("repair", src, out)
    assert code == 2 and stdout == "" and "output format" in stderr and not out.exists()
    code, _, stderr = run("repair", "--mesh-format", "vtk", src, out)
    assert code == 0, stderr
    assert out.read_bytes().startswith(b"# vtk DataFile")
    result = meshio.read(out, file_format="vtk")
    assert np.array_equal(result.points[:, :2], pts)
    assert oracle.is_delaunay(pts, result.cells_dict["triangle"])


def test_repair_merge_duplicates(tmp_path):
    # A seam: vertex 0's copy (the last point) is used by the triangles on one side of it.
    pts, tris = meshgen.random_delaunay(50, seed=33)
    bad = meshgen.perturbed(pts, tris, 5, seed=33)
    seam = np.vstack([pts, pts[:1]])
    side = np.flatnonzero((bad == 0).any(axis=1))[::2]
    bad = bad.copy()
    bad[side] = np.where(bad[side] == 0, len(pts), bad[side])
    src = meshgen.write(tmp_path / "seam.ply", seam, bad, "ply")
    out = tmp_path / "out.ply"
    code, stdout, stderr = run("repair", src, out)
    assert code == 3 and stdout == "" and "duplicate" in stderr and not out.exists()
    code, stdout, stderr = run("repair", "--merge-duplicates", "--format", "json", src, out)
    assert code == 0, stderr
    assert json.loads(stdout)["delaunay"] is True
    result = meshio.read(out)
    assert np.array_equal(result.points[:, :2], seam)  # every vertex kept, the copy too
    new = result.cells_dict["triangle"]
    assert oracle.is_delaunay(pts, np.where(new == len(pts), 0, new))  # the copy welded to vertex 0
    assert run("verify", "--merge-duplicates", out)[0] == 0


def test_new_triangles_get_nan_and_zero_cell_data(tmp_path):
    # Unchanged triangles keep their cell data; new ones get NaN (floats) and 0 (unsigned).
    pts, tris = meshgen.random_delaunay(80, seed=34)
    bad = meshgen.perturbed(pts, tris, 10, seed=34)
    weight = np.linspace(0.5, 1.5, len(bad))
    label = np.arange(1, len(bad) + 1, dtype=np.uint16)
    src = tmp_path / "in.vtk"
    meshio.write(
        src,
        meshio.Mesh(
            np.column_stack([pts, np.zeros(len(pts))]),
            [("triangle", bad)],
            cell_data={"weight": [weight], "label": [label]},
        ),
    )
    out = tmp_path / "out.vtk"
    code, stdout, stderr = run("repair", "--format", "json", src, out)
    assert code == 0, stderr
    result = meshio.read(out)
    new = result.cells_dict["triangle"]
    assert oracle.is_delaunay(pts, new)
    got_weight, got_label = result.cell_data["weight"][0], result.cell_data["label"][0]
    assert got_weight.dtype.kind == "f" and got_label.dtype.kind == "u"  # (VTK stores them big-endian)
    original = {tuple(t): i for i, t in enumerate(bad.tolist())}
    source = np.array([original.get(tuple(t), -1) for t in new.tolist()])
    kept = source >= 0
    assert (~kept).any() and kept.sum() == json.loads(stdout)["unchanged_triangles"]
    assert np.array_equal(got_weight[kept], weight[source[kept]]) and np.isnan(got_weight[~kept]).all()
    assert np.array_equal(got_label[kept], label[source[kept]]) and (got_label[~kept] == 0).all()
