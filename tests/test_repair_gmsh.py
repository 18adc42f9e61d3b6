"""``delcheck repair`` of Gmsh files, and the read-back of every file meshio writes.

Finding ``repair-gmsh-output`` (docs/robustness.md): a Gmsh 4.1 input was repaired into a
``.msh`` delcheck could not read back (KeyError), one without physical tags could not be
written at all (KeyError 'gmsh:physical', exit 2), and the self-check verified the arrays,
not the file. Now meshio's Gmsh 4.1 writer gets consistent tags, and write_mesh reads every
file meshio wrote back before the rename: a file that does not hold the mesh is exit 4, and
nothing is written.
"""

from __future__ import annotations

import os
import warnings
from pathlib import Path

import meshgen
import meshio
import numpy as np
import pytest
from click.testing import CliRunner

from delcheck import repair_file
from delcheck.cli import main
from delcheck.errors import InternalError
from delcheck.io import read_mesh, write_mesh

FUZZ = Path(__file__).resolve().parent / "fixtures" / "fuzz"
GMSH_REPRODUCERS = [
    "repair_gmsh41_physical.msh",
    "repair_gmsh41_without_physical.msh",
    "repair_gmsh22_any_extension.msh",
]


def run(*args):
    result = CliRunner().invoke(main, [str(a) for a in args])
    return result.exit_code, result.stdout, result.stderr


def bits(a):
    return np.ascontiguousarray(a, dtype=np.float64).view(np.uint64)


@pytest.mark.parametrize("name", GMSH_REPRODUCERS)
@pytest.mark.parametrize("ext", [".msh", ".obj", ".ply", ".vtk", ".vtu", ".off"])
def test_gmsh_reproducers_repair_into_files_that_read_back(tmp_path, name, ext):
    src = FUZZ / name
    out = tmp_path / f"out{ext}"
    code, _, err = run("repair", src, out)
    assert (code, err) == (0, "")
    assert run("verify", out)[0] == 0
    before, back = read_mesh(src), read_mesh(out)
    assert np.array_equal(bits(back.points[:, :2]), bits(before.points[:, :2]))
    assert back.triangles.tolist() == [[0, 1, 2]]
    assert os.listdir(tmp_path) == [out.name]


def _gmsh41_with_entities(path, points, triangles, physical=5, geometrical=3):
    """A Gmsh 4.1 file as Gmsh writes one: nodes on surface entity (2, geometrical) with a
    physical group, so the file has $Entities."""
    n = len(points)
    mesh = meshio.Mesh(
        np.column_stack([points, np.zeros(n)]),
        [("triangle", triangles)],
        point_data={"gmsh:dim_tags": np.tile([2, geometrical], (n, 1))},
        cell_data={
            "gmsh:physical": [np.full(len(triangles), physical)],
            "gmsh:geometrical": [np.full(len(triangles), geometrical)],
        },
    )
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        meshio.write(path, mesh, file_format="gmsh", binary=False)
    return path


@pytest.mark.parametrize("out_name", ["out.msh", "out22.msh"])
def test_gmsh41_with_physical_groups_keeps_its_tags(tmp_path, out_name):
    pts, tris = meshgen.random_delaunay(40, 7)
    bad = meshgen.perturbed(pts, tris, 8, 7)
    src = _gmsh41_with_entities(tmp_path / "in.msh", pts, bad)
    assert set(read_mesh(src).triangle_data) == {"gmsh:physical", "gmsh:geometrical"}
    out = tmp_path / out_name
    summary = repair_file(src, out, output_format="gmsh22" if "22" in out_name else None)
    assert summary.result.flips > 0 and summary.delaunay
    back = read_mesh(out)
    # every triangle, new ones included, on the input's physical group and entity (not -1)
    assert back.triangle_data["gmsh:physical"].tolist() == [5] * len(back.triangles)
    assert back.triangle_data["gmsh:geometrical"].tolist() == [3] * len(back.triangles)
    assert np.array_equal(bits(back.points), bits(read_mesh(src).points))
    assert run("verify", out)[0] == 0


def test_a_file_that_does_not_read_back_is_an_internal_error(tmp_path, monkeypatch):
    """meshio writes a file with one coordinate changed: exit 4, one line, nothing written."""
    real = meshio.write

    def corrupting(filename, mesh, *args, **kwargs):
        mesh.points = mesh.points.copy()
        mesh.points[0, 0] = np.nextafter(mesh.points[0, 0], np.inf)
        return real(filename, mesh, *args, **kwargs)

    monkeypatch.setattr(meshio, "write", corrupting)
    pts = np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]])
    for ext in (".vtk", ".msh", ".mesh"):  # (meshio writes these; OBJ, OFF and PLY have fast writers)
        with pytest.raises(InternalError, match="does not read back"):
            write_mesh(tmp_path / f"t{ext}", pts, np.array([[0, 1, 2]]))
    out = tmp_path / "out.vtu"
    code, _, err = run("repair", FUZZ / "repair_gmsh41_physical.msh", out)
    assert code == 4 and err.count("\n") == 1 and "does not read back" in err
    assert os.listdir(tmp_path) == []  # no target, no temporary file


def test_unreadable_output_of_meshio_is_refused(tmp_path):
    """meshio's UGRID writer writes 2D triangles its reader rejects: exit 4, not a bad file."""
    pts = np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]])
    with pytest.raises(InternalError, match="ugrid file written does not read back"):
        write_mesh(tmp_path / "t.ugrid", pts, np.array([[0, 1, 2]]))
    assert os.listdir(tmp_path) == []
