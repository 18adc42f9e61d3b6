"""The CLI contract: exit codes, JSON fields, stdout/stderr discipline."""

import json
import os
import subprocess
import sys
from pathlib import Path

import meshgen
import numpy as np
import oracle
import pytest
from click.testing import CliRunner

from delcheck.cli import main

JSON_FIELDS = {
    "file",
    "points",
    "triangles",
    "mode",
    "delaunay",
    "non_delaunay_edges",
    "unused_points",
    "boundary_is_convex_hull",
    "cocircular_edges",
    "findings",
}


def run(*args):
    result = CliRunner().invoke(main, list(map(str, args)), catch_exceptions=False)
    return result.exit_code, result.stdout, result.stderr


@pytest.fixture
def delaunay_file(tmp_path):
    pts, tris = meshgen.random_delaunay(40, seed=1)
    return meshgen.write(tmp_path / "d.ply", pts, tris, "ply"), pts, tris


@pytest.fixture
def flipped_file(tmp_path):
    pts, tris = meshgen.random_delaunay(40, seed=2)
    tris = meshgen.perturbed(pts, tris, 5, seed=2)
    return meshgen.write(tmp_path / "f.obj", pts, tris, "obj"), pts, tris


def test_exit_0_and_json_fields(delaunay_file):
    path, pts, tris = delaunay_file
    code, out, err = run("verify", "--format", "json", path)
    assert code == 0 and err == ""
    lines = out.splitlines()
    assert len(lines) == 1
    doc = json.loads(lines[0])
    assert JSON_FIELDS <= set(doc)
    assert doc["file"] == str(path) and doc["points"] == 40 and doc["triangles"] == len(tris)
    assert doc["mode"] == "delaunay" and doc["delaunay"] is True
    assert doc["non_delaunay_edges"] == [] and doc["unused_points"] == []
    assert doc["boundary_is_convex_hull"] is True and doc["findings"] == []


def test_exit_1_lists_exactly_the_oracles_edges(flipped_file):
    path, pts, tris = flipped_file
    code, out, err = run("verify", "--format", "json", path)
    assert code == 1 and err == ""
    doc = json.loads(out)
    expected = [[list(e), list(o)] for e, o in oracle.non_delaunay_edges(pts, tris)]
    assert expected, "the fixture should have non-Delaunay edges"
    assert [[e["edge"], e["opposite"]] for e in doc["non_delaunay_edges"]] == expected
    assert all(e["angle_excess_deg"] > 0 for e in doc["non_delaunay_edges"])
    assert doc["delaunay"] is False


def test_text_output_has_a_table(flipped_file):
    path, pts, tris = flipped_file
    code, out, err = run("verify", path)
    assert code == 1 and "NOT DELAUNAY" in out and "Non-Delaunay edges" in out
    assert "\x1b[" not in out  # no colour when not on a terminal


def test_table_truncates_with_a_count(flipped_file):
    path, _, _ = flipped_file
    code, out, _ = run("verify", "--max-rows", "1", path)
    assert code == 1 and "more (use --format json" in out


def test_exit_2_for_unreadable_file(tmp_path):
    bad = tmp_path / "garbage.ply"
    bad.write_bytes(b"\x00\x01not a mesh at all")
    code, out, err = run("verify", bad)
    assert code == 2 and out == ""
    assert err.count("\n") == 1 and str(bad) in err and "Traceback" not in err


def test_exit_2_for_missing_file_and_json_error_object(tmp_path):
    missing = tmp_path / "nope.obj"
    code, out, err = run("verify", "--format", "json", missing)
    assert code == 2
    doc = json.loads(out)
    assert doc["file"] == str(missing) and doc["exit_code"] == 2 and doc["error"]
    assert str(missing) in err


def test_url_without_a_cluster_names_the_distributed_verify(flipped_file, tmp_path, monkeypatch):
    """A URL is read by --workers/--scheduler only: one line naming it, exit 2; a local name with :// is a file."""
    for url in ("s3://bucket/terrain.ply", "file:///nowhere/m.ply", "nosuchfs://host/m.ply"):
        code, out, err = run("verify", url)
        assert code == 2 and out == ""
        assert (
            err
            == f"delcheck: {url}: URLs are read by the distributed verify only: add --workers N or --scheduler ADDRESS\n"
        )
    (tmp_path / "a:").mkdir()
    os.replace(flipped_file[0], tmp_path / "a:" / "f.obj")
    monkeypatch.chdir(tmp_path)
    code, out, err = run("verify", "--format", "json", "a://f.obj")
    assert code == 1 and json.loads(out)["file"] == "a://f.obj" and err == ""


def test_exit_2_for_usage_error(delaunay_file):
    code, _, err = run("verify", "--tolerance", "-1", delaunay_file[0])
    assert code == 2 and "tolerance" in err.lower()
    code, _, _ = run("verify")
    assert code == 2


def test_exit_3_for_invalid_triangulation(tmp_path):
    pts = np.array([[0.0, 0.0], [2.0, 0.0], [1.0, 1.0], [1.0, 2.0]])
    path = meshgen.write(tmp_path / "fold.off", pts, np.array([[0, 1, 2], [0, 1, 3]]), "off")
    code, out, err = run("verify", "--format", "json", path)
    assert code == 3
    doc = json.loads(out)
    assert doc["valid"] is False and doc["delaunay"] is False
    assert [f["code"] for f in doc["findings"]] == ["folded_edges"]
    assert err.startswith(f"delcheck: {path}: not a valid triangulation")


def test_exit_3_for_nan(tmp_path):
    path = tmp_path / "nan.obj"
    path.write_text("v 0 0 0\nv 1 0 0\nv nan 1 0\nf 1 2 3\n")
    code, out, err = run("verify", path)
    assert code == 3 and "NaN" in err


def test_exit_4_for_unexpected_error_with_traceback_only_under_debug(delaunay_file, monkeypatch):
    import delcheck.check

    def boom(*args, **kwargs):
        raise RuntimeError("kaboom")

    monkeypatch.setattr(delcheck.check, "verify", boom)
    code, out, err = run("verify", delaunay_file[0])
    assert code == 4 and "internal error: RuntimeError: kaboom" in err and "Traceback" not in err
    code, out, err = run("verify", "--debug", delaunay_file[0])
    assert code == 4 and "Traceback" in err


def test_several_files_json_lines_and_worst_exit_code(delaunay_file, flipped_file, tmp_path):
    missing = tmp_path / "missing.ply"
    code, out, err = run("verify", "--format", "json", delaunay_file[0], flipped_file[0], missing)
    docs = [json.loads(line) for line in out.splitlines()]
    assert [d["file"] for d in docs] == [str(delaunay_file[0]), str(flipped_file[0]), str(missing)]
    assert [d["exit_code"] for d in docs] == [0, 1, 2]
    assert code == 2


def test_constrained_mode_on_a_domain_with_a_hole(tmp_path):
    pts, tris, segments = meshgen.square_with_hole()
    path = meshgen.write(tmp_path / "hole.ply", pts, tris, "ply")
    code, out, _ = run("verify", "--format", "json", path)
    doc = json.loads(out)
    assert code == 1 and doc["boundary_is_convex_hull"] is False and doc["non_delaunay_edges"] == []
    code, out, _ = run("verify", "--format", "json", "--constrained", path)
    assert code == 0 and json.loads(out)["mode"] == "constrained"


def test_merge_duplicates(tmp_path):
    pts = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0], [1.0, 1.0]])
    path = meshgen.write(tmp_path / "seam.obj", pts, np.array([[0, 1, 4], [0, 2, 3]]), "obj")
    assert run("verify", path)[0] == 3
    code, out, _ = run("verify", "--format", "json", "--merge-duplicates", path)
    assert code == 0
    assert "merged_duplicates" in [f["code"] for f in json.loads(out)["findings"]]


def test_tolerance_accepts_slightly_bad_edges(tmp_path):
    eps = 1e-9  # d slightly inside the circle through a, b, c
    pts = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0 + eps]])
    path = meshgen.write(tmp_path / "near.ply", pts, np.array([[0, 1, 3], [1, 2, 3]]), "ply")
    assert run("verify", path)[0] == 1
    code, out, _ = run("verify", "--format", "json", "--tolerance", "0.001", path)
    assert code == 0 and json.loads(out)["tolerated_edges"] == 1


def test_height_field_is_reported(tmp_path):
    pts, tris = meshgen.terrain(50, seed=3)
    path = meshgen.write(tmp_path / "tin.ply", pts, tris, "ply")
    code, out, _ = run("verify", "--format", "json", path)
    doc = json.loads(out)
    assert doc["projection"] == "height_field" and "height_field" in [f["code"] for f in doc["findings"]]
    assert code == (0 if not oracle.non_delaunay_edges(pts[:, :2], tris) else 1)


def test_version_and_help_as_a_process():
    out = subprocess.run([sys.executable, "-m", "delcheck", "--version"], capture_output=True, text=True)
    assert out.returncode == 0 and "0.1.0" in out.stdout
    out = subprocess.run(
        [sys.executable, "-c", "import sys, delcheck.cli; print('numpy' in sys.modules, 'meshio' in sys.modules)"],
        capture_output=True,
        text=True,
    )
    assert out.stdout.split() == ["False", "False"]
    for command in ([], ["verify"]):
        out = subprocess.run([sys.executable, "-m", "delcheck", *command, "--help"], capture_output=True, text=True)
        assert out.returncode == 0 and "Usage" in out.stdout


# What `delcheck verify` of a small clean mesh must not load: each is imported only where it is needed
# (rich for text output, rich.table for a report with a table, rich's emoji names never, numpy.ma by
# np.unique, secrets/shutil/tempfile for writing and standard input, traceback for --debug, meshio for
# formats delcheck does not read itself).
NOT_FOR_A_CLEAN_VERIFY = {"numpy.ma", "secrets", "shutil", "tempfile", "traceback", "meshio", "numba", "scipy"}


def imported_by_cli(args, cwd):
    """The exit code of ``python -m delcheck ARGS`` and every module it imported (``-X importtime``)."""
    import delcheck

    home = str(Path(delcheck.__file__).resolve().parent.parent)  # the child runs the delcheck imported here
    env = {**os.environ, "PYTHONPATH": home + os.pathsep + os.environ.get("PYTHONPATH", "")}
    done = subprocess.run(
        [sys.executable, "-X", "importtime", "-m", "delcheck", *map(str, args)],
        cwd=cwd,
        env=env,
        capture_output=True,
        text=True,
    )
    lines = [line for line in done.stderr.splitlines() if line.startswith("import time:") and "|" in line]
    return done.returncode, {line.rsplit("|", 1)[1].strip() for line in lines}


@pytest.mark.parametrize(
    "output, loaded, not_loaded",
    [
        ("json", {"numpy", "click"}, NOT_FOR_A_CLEAN_VERIFY | {"rich", "rich.console"}),
        ("text", {"numpy", "click", "rich.console"}, NOT_FOR_A_CLEAN_VERIFY | {"rich.table", "rich._emoji_codes"}),
    ],
)
def test_verify_of_a_clean_mesh_imports_only_what_it_needs(tmp_path, output, loaded, not_loaded):
    pts, tris = meshgen.random_delaunay(200, seed=3)
    path = meshgen.write(tmp_path / "small.ply", pts, tris, "ply_binary")
    code, modules = imported_by_cli(["verify", "--format", output, path], cwd=tmp_path)
    assert code == 0
    assert loaded <= modules  # the import log is read at all
    assert not modules & not_loaded, sorted(modules & not_loaded)


def test_text_report_with_a_table_loads_rich_table(flipped_file, tmp_path):
    code, modules = imported_by_cli(["verify", flipped_file[0]], cwd=tmp_path)
    assert code == 1 and "rich.table" in modules and "rich._emoji_codes" not in modules


def test_the_command_line_runs_openblas_in_one_thread_unless_told(monkeypatch):
    from delcheck.engine import single_threaded_blas

    monkeypatch.delenv("OPENBLAS_NUM_THREADS", raising=False)
    single_threaded_blas()
    assert os.environ["OPENBLAS_NUM_THREADS"] == "1"
    monkeypatch.setenv("OPENBLAS_NUM_THREADS", "4")
    single_threaded_blas()
    assert os.environ["OPENBLAS_NUM_THREADS"] == "4"


def test_star_command_matches_the_oracle(flipped_file):
    path, pts, tris = flipped_file
    bad = oracle.non_delaunay_edges(pts, tris)
    (i, j), _ = bad[0]
    code, out, err = run("star", "--format", "json", path, i)
    assert code == 1 and err == ""
    doc = json.loads(out)
    assert doc["vertex"] == i
    neighbours = {b for a, b in oracle.interior_edges(tris) + oracle.boundary_edges(tris) if a == i} | {
        a for a, b in oracle.interior_edges(tris) + oracle.boundary_edges(tris) if b == i
    }
    assert set(doc["link"]) == neighbours
    failing = {tuple(sorted(e["edge"])) for e in doc["edges"] if not e["delaunay"]}
    assert failing == {e for e, _ in bad if i in e}
    # The link is counter-clockwise around the vertex.
    centre = pts[i]
    angles = np.unwrap([np.arctan2(*(pts[w] - centre)[::-1]) for w in doc["link"]])
    assert np.all(np.diff(angles) > 0)


def test_star_command_rejects_a_bad_vertex(delaunay_file):
    code, out, err = run("star", delaunay_file[0], 999)
    assert code == 2 and out == "" and "VERTEX" in err


@pytest.mark.parametrize("fmt", ["gmsh", "gmsh22", "vtk"])
def test_quality_mesh_in_gmsh_and_vtk_files(tmp_path, fmt):
    """A Triangle quality mesh (conforming Delaunay) of a square, written as gmsh MSH / VTK."""
    import meshio
    import triangle

    square = {"vertices": [[0, 0], [1, 0], [1, 1], [0, 1]], "segments": [[0, 1], [1, 2], [2, 3], [3, 0]]}
    out = triangle.triangulate(square, "pq30a0.002Q")
    pts, tris = out["vertices"], out["triangles"]
    path = tmp_path / ("mesh.msh" if fmt.startswith("gmsh") else "mesh.vtk")
    meshio.write(
        str(path), meshio.Mesh(np.column_stack([pts, np.zeros(len(pts))]), [("triangle", tris)]), file_format=fmt
    )
    code, out_json, _ = run("verify", "--format", "json", path)
    doc = json.loads(out_json)
    expected = [[list(e), list(o)] for e, o in oracle.non_delaunay_edges(pts, tris)]
    assert [[e["edge"], e["opposite"]] for e in doc["non_delaunay_edges"]] == expected
    assert code == (0 if not expected and oracle.is_delaunay(pts, tris) else 1)
    assert doc["triangles"] == len(tris) and doc["points"] == len(pts)


BAD_INPUTS = {
    # code: (OBJ text, exit code, words the stderr line must contain)
    "nonfinite_coordinates": ("v 0 0 0\nv 1 0 0\nv 0 inf 0\nf 1 2 3\n", 3, "NaN or infinite"),
    "index_out_of_range": ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nf 1 2 9\n", 3, "outside"),
    "repeated_index": ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nf 1 2 2\n", 3, "repeat a vertex"),
    "no_triangles": ("v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n", 3, "no triangle cells"),
    "zero_area_triangles": ("v 0 0 0\nv 1 0 0\nv 2 0 0\nv 1 1 0\nf 1 2 4\nf 2 3 4\nf 1 2 3\n", 3, "zero area"),
    "duplicate_points": ("v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 1 1 0\nf 1 2 5\nf 1 3 4\n", 3, "share coordinates"),
    "non_manifold_edges": (
        "v 0 0 0\nv 1 0 0\nv 0.5 1 0\nv 0.5 -1 0\nv 0.6 2 0\nf 1 2 3\nf 2 1 4\nf 1 2 5\n",
        3,
        "more than two triangles",
    ),
    "folded_edges": ("v 0 0 0\nv 2 0 0\nv 1 1 0\nv 1 2 0\nf 1 2 3\nf 1 2 4\n", 3, "same side"),
    "overlapping_triangles": (
        "v 0 0 0\nv 2 0 0\nv 1 2 0\nv 0 1 0\nv 2 1 0\nv 1 -1 0\nf 1 2 3\nf 4 6 5\n",
        3,
        "overlap",
    ),
}


@pytest.mark.parametrize("code", sorted(BAD_INPUTS))
def test_every_bad_input_class_exit_code_and_message(tmp_path, code):
    text, exit_code, words = BAD_INPUTS[code]
    path = tmp_path / f"{code}.obj"
    path.write_text(text)
    before = path.read_bytes()
    status, out, err = run("verify", "--format", "json", path)
    assert status == exit_code
    doc = json.loads(out)
    assert code in [f["code"] for f in doc["findings"]]
    assert err.count("\n") == 1 and err.startswith(f"delcheck: {path}: ") and words in err
    assert path.read_bytes() == before


@pytest.mark.parametrize(
    "text,code,exit_code",
    [
        ("v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0.3 0.3 0\nf 1 2 3\n", "unused_points", 1),
        ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 3 2\n", "reoriented_triangles", 0),
    ],
)
def test_warnings_keep_the_verdict(tmp_path, text, code, exit_code):
    path = tmp_path / "w.obj"
    path.write_text(text)
    status, out, err = run("verify", "--format", "json", path)
    assert status == exit_code and err == ""
    assert code in [f["code"] for f in json.loads(out)["findings"]]


def test_paper_method_text_report_with_flagged_boundary_edges():
    code, out, err = run("verify", "--method", "paper", "examples/non_delaunay.ply")
    assert code == 1 and err == "" and "Non-Delaunay edges" in out


# --------------------------------------------------------------------------
# interrupts: exit 130, at a known moment (tests/paused.py), never another code


def test_interrupts_are_held_until_the_job_returns():
    """Ctrl-C and SIGTERM during the library call are held: the call runs to its end, then the interrupt."""
    import signal

    from delcheck import cli

    def interrupt(signum, frame):  # what SIGTERM does under delcheck's entry(); never pytest's death
        raise KeyboardInterrupt

    # SIGINT's default (a background job's may be "ignore"), and SIGTERM as in entry().
    saved = signal.signal(signal.SIGINT, signal.default_int_handler), signal.signal(signal.SIGTERM, interrupt)
    try:
        _held_interrupts(cli)
    finally:
        signal.signal(signal.SIGINT, saved[0])
        signal.signal(signal.SIGTERM, saved[1])


def _held_interrupts(cli):
    """The job signals its own process; every signal must wait for the job's end."""
    import os
    import signal

    handlers = signal.getsignal(signal.SIGINT), signal.getsignal(signal.SIGTERM)
    steps = []

    def job():
        os.kill(os.getpid(), signal.SIGINT)  # (a handler runs before the next line)
        steps.append("SIGINT sent")
        os.kill(os.getpid(), signal.SIGTERM)  # only ever sent once SIGINT was held
        steps.append("SIGTERM sent")
        return "result"

    with pytest.raises(KeyboardInterrupt):
        cli._run("mesh.ply", False, job)
    assert steps == ["SIGINT sent", "SIGTERM sent"]
    assert (signal.getsignal(signal.SIGINT), signal.getsignal(signal.SIGTERM)) == handlers  # restored
    assert cli._run("mesh.ply", False, lambda: "result") == ("result", None, None)  # nothing pending now


@pytest.mark.parametrize("signame", ["SIGINT", "SIGTERM"])
def test_interrupted_verify_exits_130(tmp_path, delaunay_file, signame):
    """A signal during verify's check: 130 once the check returns, and no report."""
    import signal

    import paused

    path, _, _ = delaunay_file
    proc = paused.start("check", ["verify", "--format", "json", path], tmp_path)
    proc.wait_ready()
    proc.proc.send_signal(getattr(signal, signame))
    code, stdout, stderr = proc.resume()
    assert (code, stdout) == (130, ""), (code, stderr)
    assert stderr.split() == ["delcheck:", "interrupted"]


@pytest.mark.parametrize("signame", ["SIGINT", "SIGTERM"])
def test_sigterm_outside_the_job_exits_130(tmp_path, delaunay_file, signame):
    """A signal after the check, while the report is written: 130 too (not the default action of SIGTERM)."""
    import signal

    import paused

    path, _, _ = delaunay_file
    proc = paused.start("render", ["verify", "--format", "json", path], tmp_path)
    proc.wait_ready()
    proc.proc.send_signal(getattr(signal, signame))
    code, stdout, stderr = proc.resume()
    assert (code, stdout) == (130, ""), (code, stderr)
    assert stderr.split() == ["delcheck:", "interrupted"]
