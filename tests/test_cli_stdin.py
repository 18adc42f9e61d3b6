"""FILE ``-``: a mesh on standard input, through a real pipe (``cat m.ply | delcheck verify ...``)."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import meshgen
import meshio
import numpy as np
import oracle
import pytest
from click.testing import CliRunner

from delcheck.cli import main
from delcheck.io import read_mesh

SRC = Path(__file__).resolve().parent.parent / "src"


def piped(tmp_path: Path, source: Path, *args: str) -> tuple[int, str, str]:
    """``cat source | python -m delcheck args`` with a private TMPDIR, which must be left empty."""
    tmpdir = tmp_path / "tmpdir"
    tmpdir.mkdir(exist_ok=True)
    env = {
        **os.environ,
        "TMPDIR": str(tmpdir),
        "PYTHONPATH": os.pathsep.join(filter(None, [str(SRC), os.environ.get("PYTHONPATH")])),
    }
    cat = subprocess.Popen(["cat", str(source)], stdout=subprocess.PIPE)
    proc = subprocess.run(
        [sys.executable, "-m", "delcheck", *args],
        stdin=cat.stdout,
        capture_output=True,
        text=True,
        env=env,
        cwd=tmp_path,
        timeout=120,
    )
    cat.stdout.close()
    cat.wait()
    assert list(tmpdir.iterdir()) == [], "the copy of standard input was not removed"
    return proc.returncode, proc.stdout, proc.stderr


@pytest.fixture
def flipped(tmp_path):
    pts, tris = meshgen.random_delaunay(60, seed=11)
    tris = meshgen.perturbed(pts, tris, 6, seed=11)
    pts3 = np.column_stack([pts, np.zeros(len(pts))])
    return pts, pts3, tris


def test_verify_binary_ply_through_a_pipe(tmp_path, flipped):
    pts, pts3, tris = flipped
    path = tmp_path / "m.ply"
    meshio.write(path, meshio.Mesh(pts3, [("triangle", tris.astype(np.int32))]), binary=True)
    assert b"binary_little_endian" in path.read_bytes()[:100]
    code, out, err = piped(tmp_path, path, "verify", "--format", "json", "--input-format", "ply", "-")
    doc = json.loads(out)
    expected = [[list(e), list(o)] for e, o in oracle.non_delaunay_edges(pts, tris)]
    assert expected and code == 1 and err == "" and doc["file"] == "-"
    assert [[e["edge"], e["opposite"]] for e in doc["non_delaunay_edges"]] == expected


def test_verify_binary_gmsh_through_a_pipe_uses_meshio(tmp_path, flipped):
    pts, pts3, tris = flipped
    path = tmp_path / "m.msh"
    cell_data = {
        "gmsh:physical": [np.ones(len(tris), dtype=np.int32)],
        "gmsh:geometrical": [np.ones(len(tris), dtype=np.int32)],
    }
    meshio.write(path, meshio.Mesh(pts3, [("triangle", tris)], cell_data=cell_data), file_format="gmsh", binary=True)
    code, out, err = piped(tmp_path, path, "verify", "--format", "json", "--input-format", "gmsh", "-")
    expected = [[list(e), list(o)] for e, o in oracle.non_delaunay_edges(pts, tris)]
    assert code == 1 and err == ""
    assert [[e["edge"], e["opposite"]] for e in json.loads(out)["non_delaunay_edges"]] == expected


def test_repair_from_a_pipe(tmp_path, flipped):
    pts, pts3, tris = flipped
    path = tmp_path / "m.ply"
    meshio.write(path, meshio.Mesh(pts3, [("triangle", tris.astype(np.int32))]), binary=True)
    code, out, err = piped(tmp_path, path, "repair", "--format", "json", "--input-format", "ply", "-", "out.ply")
    assert code == 0 and err == "" and json.loads(out)["file"] == "-"
    back = read_mesh(tmp_path / "out.ply")
    assert back.points.tobytes() == pts3.tobytes()
    assert oracle.mesh_problems(back.points, back.triangles) == [] and oracle.is_delaunay(back.points, back.triangles)


def test_garbage_on_stdin_is_one_line_exit_2(tmp_path):
    path = tmp_path / "junk"
    path.write_bytes(b"ply\nformat binary_little_endian 1.0\nelement vertex 99\nend_header\n\x00\x01")
    code, out, err = piped(tmp_path, path, "verify", "--input-format", "ply", "-")
    assert code == 2 and out == "" and err.count("\n") == 1 and err.startswith("delcheck: -: ")


def run(*args, stdin=b""):
    result = CliRunner().invoke(main, list(args), input=stdin)
    return result.exit_code, result.stdout, result.stderr


@pytest.mark.parametrize(
    "args, message",
    [
        (("verify", "-"), "FILE - reads standard input: give its format with --input-format"),
        (("verify", "--input-format", "ply", "-", "-"), "standard input (-) can be given once only"),
        (("repair", "-", "out.ply"), "FILE - reads standard input: give its format with --input-format"),
        (("repair", "--input-format", "ply", "--in-place", "-"), "--in-place cannot replace standard input"),
        (("repair", "--input-format", "ply", "m.ply", "-"), "OUT - : a repair is written to a file"),
    ],
)
def test_usage_errors(tmp_path, monkeypatch, args, message):
    monkeypatch.chdir(tmp_path)
    code, out, err = run(*args)
    assert code == 2 and out == "" and message in err
    assert list(tmp_path.iterdir()) == []


def test_triangle_format_cannot_come_on_stdin(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    code, out, err = run("verify", "--input-format", "triangle", "-", stdin=b"4 2 0 0\n")
    assert code == 2 and err == (
        "delcheck: -: Triangle's format is several files (.node, .ele, .poly) and "
        "cannot come on one stream: give the .ele's path\n"
    )


def test_stdin_beside_files_in_one_verify(tmp_path, flipped):
    """``delcheck verify --input-format ply a.ply -``: one report each, the worst exit code."""
    pts, pts3, tris = flipped
    good = meshgen.write(tmp_path / "good.ply", *meshgen.random_delaunay(20, seed=12), "ply")
    bad = tmp_path / "bad.ply"
    meshio.write(bad, meshio.Mesh(pts3, [("triangle", tris.astype(np.int32))]), binary=True)
    code, out, err = run("verify", "--format", "json", "--input-format", "ply", str(good), "-", stdin=bad.read_bytes())
    docs = [json.loads(line) for line in out.splitlines()]
    assert code == 1 and [d["file"] for d in docs] == [str(good), "-"]
    assert [d["exit_code"] for d in docs] == [0, 1]


def test_a_terminal_on_stdin_is_refused(tmp_path):
    master, slave = os.openpty()
    try:
        env = {**os.environ, "PYTHONPATH": os.pathsep.join(filter(None, [str(SRC), os.environ.get("PYTHONPATH")]))}
        proc = subprocess.run(
            [sys.executable, "-m", "delcheck", "verify", "--input-format", "ply", "-"],
            stdin=slave,
            capture_output=True,
            text=True,
            env=env,
            timeout=120,
        )
    finally:
        os.close(master)
        os.close(slave)
    assert proc.returncode == 2 and proc.stderr == (
        "delcheck: -: standard input is a terminal: pipe a mesh into it (cat mesh.ply | delcheck ...)\n"
    )
