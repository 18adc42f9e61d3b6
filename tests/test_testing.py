"""delcheck.testing: the assertions pass exactly when the oracle says so, and their messages
name the oracle's failing edges (ids and coordinates) and the finding codes."""

from __future__ import annotations

import re

import meshgen as mg
import meshio
import numpy as np
import oracle as o
import pytest
import triangle
from scipy.spatial import Delaunay

from delcheck.errors import UsageError
from delcheck.testing import SHOWN, assert_delaunay, assert_valid_triangulation


def vertex_text(points, i):
    return f"{i} ({float(points[i][0])!r}, {float(points[i][1])!r})"


@pytest.mark.parametrize("seed", range(3))
def test_triangle_and_scipy_output_pass(seed):
    pts = mg.random_points(80, seed)
    out = triangle.triangulate({"vertices": pts}, "Q")
    assert o.is_delaunay(out["vertices"], out["triangles"])
    assert_delaunay(out)
    assert_valid_triangulation(out)
    d = Delaunay(pts)
    assert o.is_delaunay(d.points, d.simplices)
    assert_delaunay(d)
    assert_delaunay(pts, d.simplices)


@pytest.mark.parametrize("flips, seed", [(1, 0), (3, 1), (12, 2)])
def test_message_names_the_first_failing_edges_with_coordinates(flips, seed):
    pts, tris = mg.random_delaunay(60, seed)
    bad = mg.perturbed(pts, tris, flips, seed)
    failing = o.non_delaunay_edges(pts, bad)
    assert failing
    with pytest.raises(AssertionError) as info:
        assert_delaunay((pts, bad))
    message = str(info.value)
    assert message.startswith(f"not Delaunay: {len(failing)} of {len(o.interior_edges(bad))} interior edges fail")
    for (i, j), (k, l) in failing[:SHOWN]:
        assert (
            f"edge {i}-{j}: {vertex_text(pts, i)}, {vertex_text(pts, j)}; "
            f"opposite {vertex_text(pts, k)}, {vertex_text(pts, l)}; "
        ) in message
    shown = re.findall(r"edge (\d+)-(\d+):", message)
    assert [tuple(map(int, e)) for e in shown] == [e for e, _ in failing[:SHOWN]]
    if len(failing) > SHOWN:
        assert f"... and {len(failing) - SHOWN} more" in message


def test_coordinates_in_the_message_round_trip_exactly():
    # Four points of a 1/10 grid, cocircular in the reals but not as floats; the
    # triangles are Qhull's (scipy 1.17). The failing edge is named bit for bit.
    pts = np.array([[0.8, 0.0], [0.8, 0.5], [0.9, 0.1], [0.9, 0.4]])
    tris = np.array([[3, 1, 0], [2, 3, 0]])
    assert o.non_delaunay_edges(pts, tris) == [((0, 3), (1, 2))]
    with pytest.raises(AssertionError) as info:
        assert_delaunay(pts, tris)
    found = re.search(r"edge 0-3: 0 \(([^,]+), ([^)]+)\), 3 \(([^,]+), ([^)]+)\)", str(info.value))
    assert [float(found.group(g)) for g in range(1, 5)] == [*pts[0], *pts[3]]
    assert "~0 deg (below float resolution)" in str(info.value)


def test_unused_points_and_hull_are_named():
    pts, tris = mg.random_delaunay(30, 3)
    pts = np.vstack([pts, [[5.0, 5.0]]])  # a point no triangle uses, outside the hull
    assert o.unused_points(pts, tris) == [30] and not o.is_convex_hull_boundary(pts, tris)
    with pytest.raises(AssertionError) as info:
        assert_delaunay(pts, tris)
    message = str(info.value)
    assert "unused_points (warning)" in message and f"vertices {vertex_text(pts, 30)}" in message
    assert "boundary_not_convex_hull (warning)" in message
    assert_valid_triangulation(pts, tris)  # valid all the same


def test_constrained():
    pts, tris, segs = mg.square_with_segments(4)
    out = triangle.triangulate({"vertices": pts, "segments": segs}, "pQ")
    interior = o.non_delaunay_edges(out["vertices"], out["triangles"])
    assert interior  # the long interior segments are not locally Delaunay ...
    assert not o.non_delaunay_edges(out["vertices"], out["triangles"], fixed=out["segments"])  # ... but fixed
    assert_delaunay(out, constrained=True)
    with pytest.raises(AssertionError, match="not Delaunay"):
        assert_delaunay(out)
    with pytest.raises(AssertionError, match="not constrained Delaunay"):
        assert_delaunay(out["vertices"], out["triangles"], constrained=True)  # no segments: nothing fixed


def test_constraint_missing_from_the_mesh_is_named():
    pts, tris = mg.random_delaunay(30, 5)
    edges = {tuple(sorted(e)) for t in tris for e in ((t[0], t[1]), (t[1], t[2]), (t[2], t[0]))}
    missing = next((i, j) for i in range(30) for j in range(i + 1, 30) if (i, j) not in edges)
    mesh = meshio.Mesh(pts, [("triangle", tris), ("line", [missing])])
    with pytest.raises(AssertionError) as info:
        assert_delaunay(mesh, constrained=True)
    assert f"constraints that are not edges: {missing[0]}-{missing[1]}" in str(info.value)
    assert "constraint_not_in_mesh (warning)" in str(info.value)


@pytest.mark.parametrize("case", ["overlap", "zero_area", "out_of_range", "duplicate"])
def test_invalid_triangulations_name_the_error_codes(case):
    pts = np.array([[0.0, 0.0], [2.0, 0.0], [2.0, 2.0], [0.0, 2.0], [1.0, 1.0]])
    tris, code, problem = {
        "overlap": ([[0, 1, 2], [5, 6, 7]], "overlapping_triangles", None),
        "zero_area": ([[0, 4, 2], [0, 1, 2]], "zero_area_triangles", "not strictly CCW"),
        "out_of_range": ([[0, 1, 7]], "index_out_of_range", "index out of range"),
        "duplicate": ([[0, 1, 3], [5, 2, 6]], "duplicate_points", None),
    }[case]
    if case == "duplicate":  # a seam: vertices 5 and 6 repeat 1 and 3, and all are used
        pts = np.vstack([pts, pts[1], pts[3]])
        assert (pts[5:] == pts[[1, 3]]).all() and not o.mesh_problems(pts, mg.ccw(pts, tris))
    elif case == "overlap":  # two triangles with no shared vertex, both around the point (1.6, 0.5)
        pts = np.vstack([pts, [[1.5, 0.2], [3.0, 0.2], [1.5, 3.0]]])
        for a, b, c in tris:
            assert {
                o.orient(pts[a], pts[b], (1.6, 0.5)),
                o.orient(pts[b], pts[c], (1.6, 0.5)),
                o.orient(pts[c], pts[a], (1.6, 0.5)),
            } == {1}
    else:
        assert any(problem in p for p in o.mesh_problems(pts, tris))
    for check in (assert_valid_triangulation, assert_delaunay):
        with pytest.raises(AssertionError) as info:
            check(pts, tris)
        message = str(info.value)
        assert message.startswith("not a valid triangulation\n")
        assert f"{code} (error)" in message
    if case == "duplicate":
        assert vertex_text(pts, 1) in message and vertex_text(pts, 5) in message


def test_valid_but_not_delaunay_passes_the_validity_assertion():
    pts, tris = mg.random_delaunay(40, 8)
    sweep = mg.sweep_triangulation(pts)
    assert not o.mesh_problems(pts, sweep) and not o.is_delaunay(pts, sweep)
    assert_valid_triangulation(pts, sweep)
    with pytest.raises(AssertionError):
        assert_delaunay(pts, sweep)


def test_the_modules_are_attributes_of_the_package():
    import delcheck
    from delcheck import strategies

    assert delcheck.testing.assert_delaunay is assert_delaunay
    assert delcheck.strategies.snapped_grids is strategies.snapped_grids


def test_usage_errors_are_not_assertion_errors():
    with pytest.raises(UsageError):
        assert_delaunay(object())
    with pytest.raises(UsageError):
        assert_valid_triangulation("mesh.obj")


def test_conforming_is_passed_through():
    out = triangle.triangulate(
        {"vertices": [[0, 0], [4, 0], [4, 1], [0, 1.0]], "segments": [[0, 1], [1, 2], [2, 3], [3, 0]]}, "pqDQ"
    )
    assert_delaunay(out, constrained=True, conforming=True)
    # One obtuse triangle: Delaunay, but its long edge is not Gabriel.
    obtuse = (np.array([[0.0, 0.0], [2.0, 0.0], [1.0, 0.25]]), np.array([[0, 1, 2]]))
    assert_delaunay(obtuse)
    with pytest.raises(AssertionError, match="boundary edge 0-1 not Gabriel"):
        assert_delaunay(obtuse, conforming=True)
