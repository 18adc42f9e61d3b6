"""Constrained mode's error paths, and line cells through files, against the oracle.

The constraints are line cells: a constraint that is not an edge of the mesh
is the warning ``constraint_not_in_mesh`` (listed in ``missing_constraints``,
and the verdict is not Delaunay); one with a vertex id outside the points or
repeating a vertex is the error ``invalid_constraints`` (exit 3). Line cells
read from OBJ (``l``), PLY (``edge`` elements), VTK and Gmsh files are the
constraints of ``verify --constrained``; ``repair --constrained`` writes them
back where the format stores them.
"""

from __future__ import annotations

import contextlib
import json
from unittest import mock

import meshgen
import meshio
import numpy as np
import oracle
import pytest
from click.testing import CliRunner

from delcheck import formats, verify
from delcheck.cli import main
from delcheck.io import read_mesh


def run(*args):
    result = CliRunner().invoke(main, list(map(str, args)), catch_exceptions=False)
    return result.exit_code, result.stdout, result.stderr


def mesh_edges(tris):
    return {tuple(sorted(e)) for e in oracle.interior_edges(tris) + oracle.boundary_edges(tris)}


def crossing_segment(pts, tris):
    """A segment between two vertices that is not an edge of the mesh (the oracle's edges)."""
    edges = mesh_edges(tris)
    for i in range(len(pts)):
        for j in range(i + 1, len(pts)):
            if (i, j) not in edges:
                return (i, j)
    raise AssertionError("every pair of vertices is an edge")


@pytest.mark.parametrize("seed", range(2))
def test_constraint_not_in_mesh(seed):
    pts, tris, segs = meshgen.square_with_segments(seed)
    extra = crossing_segment(pts, tris)
    lines = np.vstack([segs, [extra[::-1]]])  # given in either direction
    r = verify(pts, tris, lines, mode="constrained")
    assert r.valid and not r.delaunay and r.exit_code == 1
    assert r.missing_constraints == [list(extra)]
    finding = next(f for f in r.findings if f.code == "constraint_not_in_mesh")
    assert finding.severity == "warning" and finding.count == 1
    # The other edges are judged as with the constraints that are edges.
    expected = oracle.non_delaunay_edges(pts, tris, fixed=segs)
    assert [(tuple(d["edge"]), tuple(d["opposite"])) for d in r.non_delaunay_edges] == expected
    # Without the stray constraint the same mesh is constrained Delaunay (Triangle's CDT).
    assert verify(pts, tris, segs, mode="constrained").delaunay


@pytest.mark.parametrize("bad", [(0, 0), (3, -1), (2, "n")], ids=["repeated", "negative", "out-of-range"])
def test_invalid_constraints_are_an_error(bad):
    pts, tris, segs = meshgen.square_with_segments(0)
    bad = tuple(len(pts) if v == "n" else v for v in bad)
    lines = np.vstack([segs, [bad]])
    r = verify(pts, tris, lines, mode="constrained")
    assert not r.valid and not r.delaunay and r.exit_code == 3
    finding = next(f for f in r.findings if f.code == "invalid_constraints")
    assert finding.severity == "error" and finding.count == 1
    # In the default mode line cells are not constraints: the mesh is judged alone.
    assert verify(pts, tris, lines).valid


def test_invalid_constraint_in_a_file_exits_3(tmp_path):
    pts, tris, segs = meshgen.square_with_segments(1)
    path = tmp_path / "bad.vtk"
    lines = np.vstack([segs, [(5, 5)]])
    meshio.write(path, meshio.Mesh(np.column_stack([pts, np.zeros(len(pts))]), [("triangle", tris), ("line", lines)]))
    code, stdout, stderr = run("verify", "--constrained", path)
    assert code == 3 and str(path) in stderr and stderr.count("\n") == 1
    code, stdout, _ = run("verify", "--constrained", "--format", "json", path)
    assert code == 3 and "invalid_constraints" in [f["code"] for f in json.loads(stdout)["findings"]]


def write_with_lines(path, pts, tris, lines, fmt):
    p3 = np.column_stack([pts, np.zeros(len(pts))])
    if fmt == "obj":  # meshio's OBJ writer has no line cells: OBJ's own "l" records
        text = "".join(f"v {x!r} {y!r} 0.0\n" for x, y in pts.tolist())
        text += "".join(f"f {a + 1} {b + 1} {c + 1}\n" for a, b, c in np.asarray(tris).tolist())
        text += "".join(f"l {a + 1} {b + 1}\n" for a, b in np.asarray(lines).tolist())
        path.write_text(text)
        return path
    cells = [("triangle", np.asarray(tris)), ("line", np.asarray(lines))]
    if fmt == "gmsh22":
        data = {k: [np.ones(len(c[1]), dtype=np.int32) for c in cells] for k in ("gmsh:physical", "gmsh:geometrical")}
        meshio.write(path, meshio.Mesh(p3, cells, cell_data=data), file_format="gmsh22", binary=False)
    elif fmt == "ply":
        meshio.write(path, meshio.Mesh(p3, cells), binary=False)
    else:
        meshio.write(path, meshio.Mesh(p3, cells))
    return path


FILE_FORMATS = [("obj", "obj"), ("ply", "ply"), ("vtk", "vtk"), ("gmsh22", "msh")]


@pytest.mark.parametrize("fmt,ext", FILE_FORMATS, ids=["obj", "ply", "vtk", "gmsh22"])
def test_verify_constrained_reads_line_cells_from_files(tmp_path, fmt, ext):
    pts, tris, segs = meshgen.square_with_segments(2)
    flipped = meshgen.perturbed(pts, tris, 8, 2, fixed=segs)
    for name, t in (("cdt", tris), ("flipped", flipped)):
        path = write_with_lines(tmp_path / f"{name}.{ext}", pts, t, segs, fmt)
        code, stdout, stderr = run("verify", "--constrained", "--format", "json", path)
        doc = json.loads(stdout)
        assert "error" not in doc, doc
        expected = oracle.non_delaunay_edges(pts, t, fixed=segs)
        assert [(tuple(d["edge"]), tuple(d["opposite"])) for d in doc["non_delaunay_edges"]] == expected
        assert code == (0 if not expected else 1) and doc["delaunay"] == (not expected), stderr
        # The line cells were read: without them the interior segments are ordinary edges.
        assert oracle.non_delaunay_edges(pts, t) != expected or name == "flipped"


@pytest.mark.parametrize("ext", ["vtk", "ply"])
def test_repair_constrained_writes_the_line_cells_back(tmp_path, ext):
    pts, tris, segs = meshgen.square_with_segments(3)
    flipped = meshgen.perturbed(pts, tris, 10, 3, fixed=segs)
    src = write_with_lines(tmp_path / f"in.{ext}", pts, flipped, segs, ext)
    out = tmp_path / f"out.{ext}"
    code, stdout, stderr = run("repair", "--constrained", "--format", "json", src, out)
    assert code == 0 and json.loads(stdout)["inserted_points"] == 0, stderr
    result = meshio.read(out)
    assert {tuple(sorted(s)) for s in result.cells_dict["line"].tolist()} == {tuple(sorted(s)) for s in segs}
    new = result.cells_dict["triangle"]
    assert {tuple(sorted(s)) for s in segs} <= mesh_edges(new)
    assert oracle.non_delaunay_edges(pts, new, fixed=segs) == []
    assert run("verify", "--constrained", out)[0] == 0


def write_obj_polylines(path, pts, tris, polylines):
    """OBJ with the constraints as ``l`` polylines, each a list of item strings (1-based, relative, v/vt)."""
    text = "".join(f"v {x!r} {y!r} 0.0\n" for x, y in pts.tolist())
    text += "".join(f"vt {x!r} {y!r}\n" for x, y in pts.tolist())
    text += "".join(f"f {a + 1} {b + 1} {c + 1}\n" for a, b, c in np.asarray(tris).tolist())
    text += "".join("l " + " ".join(items) + "\n" for items in polylines)
    path.write_text(text)
    return path


def obj_polylines(segs, n):
    """The square's boundary as one closed polyline of 5 items (4 segments), in v/vt form; each
    interior segment as a 2-item polyline, one with relative (negative) indices, one plain."""
    segs = [tuple(s) for s in np.asarray(segs).tolist()]
    assert {tuple(sorted(s)) for s in segs[:4]} == {(0, 1), (1, 2), (2, 3), (0, 3)} and len(segs) == 6
    (a, b), (c, d) = segs[4], segs[5]
    return [[f"{v + 1}/{v + 1}" for v in (0, 1, 2, 3, 0)], [str(a - n), str(b - n)], [str(c + 1), str(d + 1)]]


@contextlib.contextmanager
def obj_reader(path_kind):
    """The fast OBJ reader with meshio unusable, or the meshio path (the fast reader declining)."""
    if path_kind == "fast":
        with mock.patch.object(meshio, "read", side_effect=AssertionError("meshio used")):
            yield
    else:
        with mock.patch.object(formats, "read", return_value=None):
            yield


@pytest.mark.parametrize("path_kind", ["fast", "meshio"])
def test_obj_polylines_are_the_constraints(tmp_path, path_kind):
    pts, tris, segs = meshgen.square_with_segments(4)
    polylines = obj_polylines(segs, len(pts))
    want = {tuple(sorted(s)) for s in segs}
    flipped = meshgen.perturbed(pts, tris, 8, 4, fixed=segs)
    with obj_reader(path_kind):
        for name, t in (("cdt", tris), ("flipped", flipped)):
            path = write_obj_polylines(tmp_path / f"{name}.obj", pts, t, polylines)
            m = read_mesh(path)
            assert m.lines.dtype == np.int64 and m.lines.shape == (6, 2)
            assert {tuple(sorted(s)) for s in m.lines.tolist()} == want
            code, stdout, stderr = run("verify", "--constrained", "--format", "json", path)
            doc = json.loads(stdout)
            expected = oracle.non_delaunay_edges(pts, t, fixed=segs)
            assert [(tuple(d["edge"]), tuple(d["opposite"])) for d in doc["non_delaunay_edges"]] == expected
            assert code == (0 if not expected else 1) and doc["delaunay"] == (not expected), stderr
            assert "constraint_not_in_mesh" not in [f["code"] for f in doc["findings"]]
        assert oracle.non_delaunay_edges(pts, tris) != []  # without the constraints the CDT is not Delaunay
        assert oracle.non_delaunay_edges(pts, flipped, fixed=segs) != []
        out = tmp_path / "out.obj"
        code, stdout, stderr = run("repair", "--constrained", "--format", "json", tmp_path / "flipped.obj", out)
        assert code == 0 and json.loads(stdout)["inserted_points"] == 0, stderr
    new = meshio.read(out).cells_dict["triangle"]
    assert want <= mesh_edges(new)
    assert oracle.non_delaunay_edges(pts, new, fixed=segs) == []


@pytest.mark.parametrize("path_kind", ["fast", "meshio"])
@pytest.mark.parametrize(
    "line,message",
    [
        ("l 3", "fewer than 2 vertices"),
        ("l 1 x", "not a vertex index"),
        ("l 1/ 2", "not a vertex index"),
        ("l 0 1", "index 0"),
    ],
)
def test_malformed_obj_polyline_exits_2(tmp_path, path_kind, line, message):
    path = tmp_path / "bad.obj"
    path.write_text(f"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n{line}\n")
    with obj_reader("meshio") if path_kind == "meshio" else contextlib.nullcontext():
        code, stdout, stderr = run("verify", "--constrained", path)
    assert code == 2 and stdout == "" and stderr.count("\n") == 1
    assert str(path) in stderr and message in stderr
