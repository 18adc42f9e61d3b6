"""Every class of bad input gets its named finding, with the ids involved."""

import numpy as np
import pytest
from scipy.spatial import Delaunay

from delcheck import verify
from delcheck.validity import convex_hull, is_valid, is_valid_reason, validate

SQUARE = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])
SQUARE_TRIS = np.array([[0, 1, 2], [0, 2, 3]])


def codes(report):
    return {f.code: f for f in report.findings}


def random_mesh(n=60, seed=0):
    pts = np.random.default_rng(seed).random((n, 2))
    return pts, Delaunay(pts).simplices.astype(np.int64)


def test_valid_delaunay_mesh_has_no_findings():
    pts, tris = random_mesh()
    r = verify(pts, tris)
    assert r.valid and r.delaunay and r.exit_code == 0
    assert r.findings == []
    assert r.boundary_is_convex_hull


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_nonfinite_coordinates(bad):
    pts, tris = random_mesh()
    pts[7, 1] = bad
    r = verify(pts, tris)
    f = codes(r)["nonfinite_coordinates"]
    assert f.severity == "error" and f.vertices == [7]
    assert r.exit_code == 3 and not r.delaunay


@pytest.mark.parametrize("bad_index", [60, 1000, -1])
def test_index_out_of_range(bad_index):
    pts, tris = random_mesh()
    tris[5, 2] = bad_index
    r = verify(pts, tris)
    assert codes(r)["index_out_of_range"].triangles == [5]
    assert r.exit_code == 3


def test_repeated_index_within_triangle():
    pts, tris = random_mesh()
    tris[3] = [4, 9, 4]
    r = verify(pts, tris)
    assert codes(r)["repeated_index"].triangles == [3]
    assert r.exit_code == 3


def test_no_triangles():
    r = verify(SQUARE, np.zeros((0, 3), dtype=np.int64))
    assert "no_triangles" in codes(r) and r.exit_code == 3


def test_zero_area_triangle():
    pts = np.array([[0.0, 0.0], [1.0, 0.0], [2.0, 0.0], [1.0, 1.0]])
    r = verify(pts, np.array([[0, 1, 3], [1, 2, 3], [0, 1, 2]]))
    assert codes(r)["zero_area_triangles"].triangles == [2]
    assert r.exit_code == 3


def test_duplicate_points_are_an_error_unless_merged():
    pts = np.vstack([SQUARE, SQUARE[2]])  # vertex 4 repeats vertex 2
    tris = np.array([[0, 1, 4], [0, 2, 3]])  # a texture-seam style split
    r = verify(pts, tris)
    assert codes(r)["duplicate_points"].vertices == [2, 4]
    assert r.exit_code == 3
    merged = verify(pts, tris, merge_duplicates=True)
    assert codes(merged)["merged_duplicates"].vertices == [4]
    assert merged.valid and merged.delaunay and merged.unused_points == []


def test_non_manifold_edge():
    pts = np.array([[0.0, 0.0], [1.0, 0.0], [0.5, 1.0], [0.5, -1.0], [0.6, 2.0]])
    tris = np.array([[0, 1, 2], [1, 0, 3], [0, 1, 4]])
    r = verify(pts, tris)
    f = codes(r)["non_manifold_edges"]
    assert f.count == 1 and f.vertices == [0, 1] and f.triangles == [0, 1, 2]
    assert r.exit_code == 3


def test_inconsistent_orientation_is_fixed_and_reported():
    pts, tris = random_mesh()
    flipped = tris.copy()
    flipped[[2, 11, 30]] = flipped[[2, 11, 30]][:, ::-1]
    r = verify(pts, flipped)
    f = codes(r)["reoriented_triangles"]
    assert f.severity == "warning" and f.count == 3 and f.triangles == [2, 11, 30]
    assert r.valid and r.delaunay and r.exit_code == 0


def test_fold_two_triangles_on_the_same_side_of_an_edge():
    pts = np.array([[0.0, 0.0], [2.0, 0.0], [1.0, 1.0], [1.0, 2.0]])
    r = verify(pts, np.array([[0, 1, 2], [0, 1, 3]]))
    f = codes(r)["folded_edges"]
    assert f.vertices == [0, 1] and f.triangles == [0, 1]
    assert r.exit_code == 3


def test_overlap_of_triangles_sharing_no_edge():
    pts = np.array([[0.0, 0.0], [2.0, 0.0], [1.0, 2.0], [0.0, 1.0], [2.0, 1.0], [1.0, -1.0]])
    r = verify(pts, np.array([[0, 1, 2], [3, 5, 4]]))
    assert codes(r)["overlapping_triangles"].severity == "error"
    assert r.exit_code == 3


def test_component_stacked_inside_a_triangle():
    big = [[0.0, 0.0], [10.0, 0.0], [0.0, 10.0]]
    small = [[1.0, 1.0], [2.0, 1.0], [1.0, 2.0]]
    r = verify(np.array(big + small), np.array([[0, 1, 2], [3, 4, 5]]))
    f = codes(r)["overlapping_triangles"]
    assert "covered 2 times" in f.message, f.message
    assert r.exit_code == 3


def test_t_junction_vertex_on_another_triangles_edge():
    pts = np.array([[0.0, 0.0], [2.0, 0.0], [1.0, 2.0], [1.0, 0.0], [1.0, -1.0]])
    # Vertex 3 lies on edge 0-1 of the first triangle.
    r = verify(pts, np.array([[0, 1, 2], [0, 4, 3], [3, 4, 1]]))
    assert "overlapping_triangles" in codes(r)
    assert r.exit_code == 3


def test_closed_surface_is_not_a_planar_triangulation():
    # An octahedron: a closed surface; its xy projection folds over itself.
    pts = np.array([[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1]], dtype=float)
    tris = np.array([[0, 2, 4], [2, 1, 4], [1, 3, 4], [3, 0, 4], [2, 0, 5], [1, 2, 5], [3, 1, 5], [0, 3, 5]])
    v = validate(pts[:, :2], tris)
    assert not v.valid
    assert {f.code for f in v.findings} & {"folded_edges", "zero_area_triangles", "duplicate_points"}


def test_unused_points_make_it_not_delaunay():
    pts, tris = random_mesh()
    pts = np.vstack([pts, [[0.5, 0.5], [0.25, 0.75]]])
    r = verify(pts, tris)
    assert r.unused_points == [60, 61] and codes(r)["unused_points"].vertices == [60, 61]
    assert r.valid and not r.delaunay and r.exit_code == 1


def l_shape():
    # A 3x3 grid of unit squares with the top-right square removed: concave.
    pts = np.array([[x, y] for y in range(4) for x in range(4)], dtype=float)
    tris = []
    for j in range(3):
        for i in range(3):
            if (i, j) == (2, 2):
                continue
            a = 4 * j + i
            tris += [[a, a + 1, a + 5], [a, a + 5, a + 4]]
    return pts, np.array(tris)


def test_concave_boundary_is_not_the_hull():
    pts, tris = l_shape()
    r = verify(pts, tris)
    assert r.valid and not r.boundary_is_convex_hull and not r.delaunay and r.exit_code == 1
    # The corner point (3, 3) is unused too: only its square was removed.
    assert r.unused_points == [15]
    c = verify(pts[:15], tris, mode="constrained")
    assert c.valid and c.delaunay and c.exit_code == 0


def test_hole_is_valid_but_not_the_hull():
    pts = np.array([[x, y] for y in range(4) for x in range(4)], dtype=float)
    tris = []
    for j in range(3):
        for i in range(3):
            if (i, j) == (1, 1):
                continue
            a = 4 * j + i
            tris += [[a, a + 1, a + 5], [a, a + 5, a + 4]]
    r = verify(pts, np.array(tris))
    assert r.valid and not r.boundary_is_convex_hull and r.exit_code == 1
    assert verify(pts, np.array(tris), mode="constrained").exit_code == 0


def test_pinched_domain_is_valid():
    pts = np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [-1.0, 0.0], [0.0, -1.0]])
    r = verify(pts, np.array([[0, 1, 2], [0, 3, 4]]))
    assert r.valid and not r.boundary_is_convex_hull


def test_hull_with_collinear_points_on_its_edges():
    pts = np.array([[0.0, 0.0], [1.0, 0.0], [2.0, 0.0], [2.0, 2.0], [0.0, 2.0]])
    r = verify(pts, np.array([[0, 1, 4], [1, 3, 4], [1, 2, 3]]))
    assert r.valid and r.boundary_is_convex_hull and r.delaunay


def test_convex_hull_against_scipy():
    from scipy.spatial import ConvexHull

    pts = np.random.default_rng(3).random((500, 2))
    assert sorted(convex_hull(pts).tolist()) == sorted(ConvexHull(pts).vertices.tolist())


def test_is_valid_triad():
    assert is_valid(SQUARE, SQUARE_TRIS)
    assert is_valid_reason(SQUARE, SQUARE_TRIS) == "Valid"
    assert is_valid_reason(SQUARE, np.array([[0, 1, 2], [0, 1, 2]])).startswith("folded_edges")


@pytest.mark.parametrize(
    "extra,expected",
    [
        ([], []),  # a grid: x repeats, (x, y) does not
        ([[3 * 0.1, 7 * 0.1]], [400]),  # a real duplicate of vertex (3, 7)
        ([[-0.0, 0.5]], [400]),  # -0.0 equals 0.0
    ],
)
def test_duplicate_groups_on_grids(extra, expected):
    from delcheck.mesh import duplicate_groups

    i, j = np.meshgrid(np.arange(20), np.arange(20), indexing="ij")
    pts = np.vstack([np.column_stack([i.ravel() * 0.1, j.ravel() * 0.1]), np.reshape(extra, (-1, 2))])
    vertex_map = duplicate_groups(pts)
    moved = np.flatnonzero(vertex_map != np.arange(len(pts)))
    assert moved.tolist() == expected
    for v in moved:
        assert pts[vertex_map[v]].tolist() == pts[v].tolist() and vertex_map[v] < v
