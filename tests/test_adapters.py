"""delcheck.verify on other libraries' objects (src/delcheck/adapters.py), against the oracle.

Every verdict is compared with tests/oracle.py on the object's own arrays,
read here straight from the object. pyvista is not a test dependency (it
pulls VTK, over 500 MB installed): its two mesh types are stood in for by
minimal classes with the attributes delcheck reads (``points``, ``faces``,
``lines``, ``strips``, ``verts``; ``points``, ``cells_dict``), in the layout
pyvista gives them (VTK's padded connectivity, uint8 cell type keys).
"""

from __future__ import annotations

import subprocess
import sys

import meshgen as mg
import meshio
import numpy as np
import pytest
import triangle
import trimesh
from scipy.spatial import ConvexHull, Delaunay
from test_verify_oracle import check

from delcheck import verify
from delcheck.errors import UsageError


def snapped(n, q, seed):
    """n random points snapped to a 1/q grid, distinct."""
    rng = np.random.default_rng(seed)
    return np.unique(np.round(rng.uniform(0, 1, (n, 2)) * q) / q, axis=0)


# --------------------------------------------------------------------------
# scipy.spatial.Delaunay


@pytest.mark.parametrize("seed", range(3))
def test_scipy_delaunay_random(seed):
    d = Delaunay(mg.random_points(60, seed))
    r = verify(d)
    assert check(r, d.points, d.simplices)["delaunay"]
    assert r.projection == "2d"


@pytest.mark.parametrize("q, seed", [(10, 0), (50, 3), (3, 1)])
def test_scipy_delaunay_snapped_grid_is_judged_exactly(q, seed):
    d = Delaunay(snapped(60, q, seed))
    check(verify(d), d.points, d.simplices)  # not Delaunay for some: the oracle decides which


def test_scipy_3d_delaunay_and_convex_hull_are_refused():
    rng = np.random.default_rng(0)
    with pytest.raises(UsageError, match="2-D"):
        verify(Delaunay(rng.uniform(size=(10, 3))))
    with pytest.raises(UsageError, match="expected"):  # its simplices are hull edges, (k, 2)
        verify(ConvexHull(rng.uniform(size=(10, 2))))


# --------------------------------------------------------------------------
# Triangle's dicts


@pytest.mark.parametrize("seed", range(2))
def test_triangle_dict_delaunay(seed):
    out = triangle.triangulate({"vertices": mg.random_points(50, seed)}, "Q")
    assert check(verify(out), out["vertices"], out["triangles"])["delaunay"]


@pytest.mark.parametrize("seed", range(2))
def test_triangle_dict_segments_are_the_constraints(seed):
    pts, _, segs = mg.square_with_segments(seed)
    out = triangle.triangulate({"vertices": pts, "segments": segs}, "pQ")  # Triangle's own dict
    r = verify(out, mode="constrained")
    assert check(r, out["vertices"], out["triangles"], "constrained", out["segments"])["delaunay"]
    assert r.constrained_edges > 0
    # The same mesh without its constraints, judged on its interior edges alone (the oracle says how).
    check(
        verify(out["vertices"], out["triangles"], mode="constrained"), out["vertices"], out["triangles"], "constrained"
    )


def test_triangle_dict_refuses_second_order_triangles_and_double_lines():
    out = triangle.triangulate({"vertices": mg.random_points(20, 0)}, "o2Q")
    with pytest.raises(UsageError, match="second-order"):
        verify(out)
    out = triangle.triangulate({"vertices": [[0, 0], [1, 0], [0, 1.0]], "segments": [[0, 1], [1, 2], [2, 0]]}, "pQ")
    with pytest.raises(UsageError, match="lines given twice"):
        verify(out, lines=[[0, 1]])
    with pytest.raises(UsageError, match="without 'triangles'"):
        verify({"vertices": out["vertices"]})


# --------------------------------------------------------------------------
# meshio.Mesh


def test_meshio_mesh_lines_constraints_and_ignored_cells():
    pts, tris, segs = mg.square_with_segments(1)
    points3 = np.column_stack([pts, np.full(len(pts), 2.5)])
    mesh = meshio.Mesh(points3, [("triangle", tris), ("line", segs), ("vertex", [[0], [1]]), ("quad", [[0, 1, 2, 3]])])
    r = verify(mesh, mode="constrained")
    check(r, pts, tris, "constrained", segs)
    assert r.projection == "planar"
    ignored = [f for f in r.findings if f.code == "ignored_cells"]
    assert len(ignored) == 1 and ignored[0].count == 3 and "1 quad, 2 vertex" in ignored[0].message


def test_meshio_mesh_height_field():
    pts, tris = mg.terrain(40, 0)
    r = verify(meshio.Mesh(pts, [("triangle", tris)]))
    check(r, pts, tris)
    assert r.projection == "height_field" and "height_field" in [f.code for f in r.findings]


def test_meshio_mesh_without_triangles_is_invalid():
    r = verify(meshio.Mesh(np.zeros((4, 2)) + np.arange(4)[:, None], [("quad", [[0, 1, 2, 3]])]))
    assert not r.valid and r.exit_code == 3


# --------------------------------------------------------------------------
# trimesh.Trimesh


def test_trimesh_planar():
    pts, tris = mg.random_delaunay(50, 4)
    mesh = trimesh.Trimesh(np.column_stack([pts, np.zeros(len(pts))]), tris, process=False)
    r = verify(mesh)
    assert check(r, pts, tris)["delaunay"] and r.projection == "planar"


def test_trimesh_not_delaunay():
    pts, tris = mg.random_delaunay(50, 5)
    bad = mg.perturbed(pts, tris, 6, 5)
    r = verify(trimesh.Trimesh(np.column_stack([pts, np.zeros(len(pts))]), bad, process=False))
    assert not check(r, pts, bad)["delaunay"]


# --------------------------------------------------------------------------
# pyvista (stand-ins with pyvista's attributes and layouts)


class PolyDataStandIn:
    """What delcheck reads of a pyvista.PolyData: VTK's padded [k, i1..ik, ...] arrays."""

    def __init__(self, points, faces=(), lines=(), strips=(), verts=()):
        self.points = np.asarray(points, dtype=np.float32 if np.asarray(points).dtype == np.float32 else np.float64)
        self.faces, self.lines = np.asarray(faces, dtype=np.int64), np.asarray(lines, dtype=np.int64)
        self.strips, self.verts = np.asarray(strips, dtype=np.int64), np.asarray(verts, dtype=np.int64)


class UnstructuredGridStandIn:
    """What delcheck reads of a pyvista.UnstructuredGrid: cells_dict keyed by VTK cell type (uint8)."""

    def __init__(self, points, cells_dict):
        self.points = np.asarray(points)
        self.cells_dict = {np.uint8(k): np.asarray(v) for k, v in cells_dict.items()}


def padded(cells):
    return np.concatenate([[len(c), *c] for c in cells]).astype(np.int64)


def test_pyvista_polydata_triangles():
    pts, tris = mg.random_delaunay(40, 6)
    bad = mg.perturbed(pts, tris, 3, 6)
    r = verify(PolyDataStandIn(np.column_stack([pts, np.zeros(len(pts))]), padded(bad)))
    assert not check(r, pts, bad)["delaunay"]
    assert r.projection == "planar"


def test_pyvista_polydata_mixed_faces_lines_strips_and_verts():
    pts, tris, segs = mg.square_with_segments(0)
    mesh = PolyDataStandIn(
        np.column_stack([pts, np.zeros(len(pts))]),
        padded([*tris, [0, 1, 2, 3], [0, 1, 2, 3, 4]]),
        padded(segs),
        strips=padded([[0, 1, 2, 3]]),
        verts=padded([[5], [6]]),
    )
    r = verify(mesh, mode="constrained")
    check(r, pts, tris, "constrained", segs)
    ignored = [f for f in r.findings if f.code == "ignored_cells"][0]
    assert "1 polygon, 1 quad, 1 triangle_strip, 2 vertex" in ignored.message


def test_pyvista_polyline_is_its_segments():
    pts = np.array([[0, 0], [1, 0], [2, 0], [1, 1], [1, -1.0]])
    tris = np.array([[0, 1, 3], [1, 2, 3], [0, 4, 1], [1, 4, 2]])
    mesh = PolyDataStandIn(pts, padded(tris), lines=padded([[0, 1, 2]]))  # one polyline 0-1-2
    r = verify(mesh, mode="constrained")
    check(r, pts, tris, "constrained", [[0, 1], [1, 2]])
    assert r.constrained_edges == 2


def test_pyvista_unstructured_grid():
    pts, tris, segs = mg.l_shape()
    grid = UnstructuredGridStandIn(
        np.column_stack([pts, np.zeros(len(pts))]), {5: tris, 3: segs, 9: [[0, 1, 2, 3]], 1: [[0]]}
    )
    r = verify(grid, mode="constrained")
    check(r, pts, tris, "constrained", segs)
    assert "1 quad, 1 vertex" in [f for f in r.findings if f.code == "ignored_cells"][0].message
    r = verify(grid)
    assert check(r, pts, tris)["delaunay"] is False  # an L is not its convex hull


def test_pyvista_bad_padding_is_a_usage_error():
    with pytest.raises(UsageError, match="padded"):
        verify(PolyDataStandIn(np.zeros((3, 3)), [3, 0, 1]))


# --------------------------------------------------------------------------
# Delaunator's flat arrays, tuples, and what is refused


def test_flat_delaunator_arrays():
    pts, tris = mg.random_delaunay(40, 7)
    bad = mg.perturbed(pts, tris, 4, 7)
    coords = pts.reshape(-1)  # [x0, y0, x1, y1, ...]
    r = verify(coords, bad.reshape(-1).astype(np.uint32))  # Delaunator's Uint32Array
    assert not check(r, pts, bad)["delaunay"]
    assert check(verify(list(coords), list(tris.reshape(-1))), pts, tris)["delaunay"]


def test_flat_arrays_of_the_wrong_length():
    with pytest.raises(UsageError, match="odd length"):
        verify(np.zeros(7), [0, 1, 2])
    with pytest.raises(UsageError, match="multiple of 3"):
        verify(np.arange(8.0), [0, 1, 2, 3])


def test_tuples():
    pts, tris, segs = mg.square_with_segments(2)
    check(verify((pts, tris)), pts, tris)
    check(verify((pts, tris, segs), mode="constrained"), pts, tris, "constrained", segs)
    with pytest.raises(UsageError, match="lines given twice"):
        verify((pts, tris, segs), lines=segs)


def test_a_path_is_pointed_to_verify_file_and_lone_points_to_triangles():
    with pytest.raises(UsageError, match="verify_file"):
        verify("mesh.obj")
    with pytest.raises(UsageError, match=r"shape \(4, 2\) alone: pass verify\(points, triangles\)"):
        verify(np.zeros((4, 2)))


@pytest.mark.parametrize("thing", [object(), [[0.0, 0.0], [1.0, 0.0]], {"points": []}, 3])
def test_unknown_objects_are_a_usage_error(thing):
    with pytest.raises(UsageError, match="cannot read a triangulation from an object of type"):
        verify(thing)


def test_objects_are_read_without_importing_their_packages(tmp_path):
    # A Triangle dict and a pyvista-like object are read by their attributes alone.
    code = (
        "import sys\n"
        "import numpy as np\n"
        "import delcheck\n"
        "pts = np.array([[0, 0], [1, 0], [1, 1], [0, 1.0]])\n"
        "class Poly:\n"
        "    points = np.column_stack([pts, np.zeros(4)])\n"
        "    faces = np.array([3, 0, 1, 2, 3, 0, 2, 3])\n"
        "assert delcheck.verify({'vertices': pts, 'triangles': [[0, 1, 2], [0, 2, 3]]}).delaunay\n"
        "assert delcheck.verify(Poly()).delaunay\n"
        "assert delcheck.verify(pts.reshape(-1), [0, 1, 2, 0, 2, 3]).delaunay\n"
        "print(sorted(m for m in ('scipy', 'meshio', 'trimesh', 'pyvista', 'vtk', 'triangle') if m in sys.modules))\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"
