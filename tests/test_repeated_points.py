"""Repeated coordinates: the point set S is a set (issue 11, part 1).

Qhull (scipy), Triangle, CGAL and Delaunator keep one copy of a repeated
point and leave the others unused. delcheck must then judge the triangulation
of S as a set: an unused copy of a used vertex is an info finding
``duplicate_points`` (naming the copy and the vertex it repeats), not an
unused point, and the verdict is the one the oracle (tests/oracle.py) gives
on the distinct points. Two used copies stay an error (exit 3).

Every expectation is built here from the triangulators' output and the
exact oracle, never from delcheck.
"""

from __future__ import annotations

import json

import numpy as np
import oracle as o
import pytest
from hypothesis import given
from hypothesis import strategies as st
from scipy.spatial import Delaunay

from delcheck import repair, verify
from delcheck.cli import main


def coordinate_groups(pts) -> dict[tuple[float, float], list[int]]:
    """Vertex ids by exact (x, y), in increasing order (-0.0 is 0.0, as ==)."""
    groups: dict[tuple[float, float], list[int]] = {}
    for i, (x, y) in enumerate(np.asarray(pts, dtype=np.float64)[:, :2].tolist()):
        groups.setdefault((x + 0.0, y + 0.0), []).append(i)
    return groups


def expected_copies(pts, tris) -> list[list[int]]:
    """``[copy, used vertex]`` for every unused vertex whose coordinates a used vertex has."""
    used = set(np.asarray(tris).reshape(-1).tolist())
    pairs = []
    for group in coordinate_groups(pts).values():
        users = [v for v in group if v in used]
        assert len(users) <= 1, "these tests build triangulations with one used copy per point"
        if users:
            pairs += [[c, users[0]] for c in group if c not in used]
    return sorted(pairs)


def assert_judged_as_a_set(pts, tris, hull_check=True):
    """verify(pts, tris) gives the oracle's verdict on S as a set, and --merge-duplicates' edges.

    ``hull_check=False`` skips the oracle's convex hull (gift wrapping in
    rationals: seconds on a thousand points).
    """
    pts = np.asarray(pts, dtype=np.float64)
    report = verify(pts, tris)
    assert report.valid, [(f.code, f.message) for f in report.findings]
    copies = expected_copies(pts, tris)
    assert report.duplicate_points == copies
    finding = [f for f in report.findings if f.code == "duplicate_points"]
    if copies:
        assert [(f.severity, f.vertices) for f in finding] == [("info", [c for c, _ in copies])]
        assert all(o.exact_points(pts[[c, v]])[0] == o.exact_points(pts[[c, v]])[1] for c, v in copies)
    else:
        assert finding == []
    # The oracle on the distinct points: every other vertex is a used one, or unused with no used copy.
    copy_ids = {c for c, _ in copies}
    nd = o.non_delaunay_edges(pts, tris)
    unused = [v for v in o.unused_points(pts, tris) if v not in copy_ids]
    distinct = np.array(sorted(set(range(len(pts))) - copy_ids))
    index = np.full(len(pts), -1)
    index[distinct] = np.arange(len(distinct))
    hull = o.is_convex_hull_boundary(pts[distinct], index[np.asarray(tris)]) if hull_check and not unused else None
    assert [(tuple(d["edge"]), tuple(d["opposite"])) for d in report.non_delaunay_edges] == nd
    assert report.cocircular_edges == o.cocircular_edges(pts, tris)
    assert report.unused_points == unused
    if hull is not None:
        assert report.boundary_is_convex_hull == hull
        assert report.delaunay == (not nd and hull)
    assert report.exit_code == (0 if report.delaunay else 1)
    # --merge-duplicates welds each copy into the lowest id with its coordinates: the same edges then.
    lowest = np.arange(len(pts))
    for group in coordinate_groups(pts).values():
        lowest[group] = group[0]
    merged = verify(pts, tris, merge_duplicates=True)
    assert merged.valid and merged.delaunay == report.delaunay

    def welded(edges):
        return sorted(
            (tuple(sorted(lowest[d["edge"]].tolist())), tuple(sorted(lowest[d["opposite"]].tolist()))) for d in edges
        )

    assert welded(merged.non_delaunay_edges) == welded(report.non_delaunay_edges)
    return report


def snapped(n: int, seed: int, steps: int) -> np.ndarray:
    """``n`` random points snapped to a 1/steps grid on the unit square: many repeats."""
    return np.round(np.random.default_rng(seed).random((n, 2)) * steps) / steps


def test_issue_scenario_qhull_on_a_snapped_grid():
    """2,000 points snapped to a 1/50 grid, scipy.spatial.Delaunay: valid, with Qhull's exact failures."""
    pts = snapped(2000, 11, 50)
    d = Delaunay(pts)
    assert len(d.coplanar) > 0  # Qhull left repeated points unused
    report = assert_judged_as_a_set(pts, d.simplices, hull_check=False)
    assert report.non_delaunay_edges  # Qhull's round-off leaves exactly non-Delaunay edges here
    assert report.exit_code == 1 and report.unused_points == []
    assert len(report.duplicate_points) == len(pts) - len(coordinate_groups(pts))


@pytest.mark.parametrize("seed", range(3))
def test_triangle_on_repeated_points(seed):
    """Shewchuk's Triangle keeps every input vertex, uses one copy of each point (not always the first)."""
    import triangle

    pts = snapped(300, seed, 12)
    out = triangle.triangulate({"vertices": pts}, "Q")
    verts = np.asarray(out["vertices"], dtype=np.float64)
    assert np.array_equal(verts, pts)
    report = assert_judged_as_a_set(verts, out["triangles"])
    assert report.delaunay and report.exit_code == 0 and report.duplicate_points


@st.composite
def repeated_point_sets(draw):
    """Integer or snapped coordinates with repeats drawn on purpose, some at hull corners."""
    k = draw(st.integers(4, 30))
    scale = draw(st.sampled_from([1.0, 0.1, 1 / 3, 2.0**-30, 1e9]))
    base = draw(st.lists(st.tuples(st.integers(-6, 6), st.integers(-6, 6)), min_size=k, max_size=k))
    repeats = draw(st.lists(st.integers(0, k - 1), min_size=1, max_size=2 * k))
    coords = base + [base[i] for i in repeats]
    order = draw(st.permutations(range(len(coords))))
    pts = np.array([coords[i] for i in order], dtype=np.float64) * scale
    distinct = np.unique(pts, axis=0)
    if len(distinct) < 3 or np.linalg.matrix_rank(distinct - distinct[0]) < 2:
        return None
    return pts


@given(repeated_point_sets(), st.sampled_from(["qhull", "triangle"]))
def test_repeated_points_property(pts, triangulator):
    if pts is None:
        return
    if triangulator == "qhull":
        tris = Delaunay(pts).simplices
    else:
        import triangle

        out = triangle.triangulate({"vertices": pts}, "Q")
        assert np.array_equal(out["vertices"], pts)
        tris = out["triangles"]
    if not len(tris):
        return
    report = assert_judged_as_a_set(pts, tris)
    # repair keeps every copy, bit for bit and unused, and its output is judged the same way
    r = repair(pts, tris)
    assert np.array_equal(r.points.view(np.uint64), pts.view(np.uint64))
    assert len(r.unused_points) == 0
    used = set(r.triangles.reshape(-1).tolist())
    assert all(c not in used for c, _ in report.duplicate_points)
    after = assert_judged_as_a_set(pts, r.triangles)
    assert after.delaunay and after.duplicate_points == report.duplicate_points


def test_unused_copies_of_an_unused_point():
    """No copy used: one point of S is not covered; the lowest copy is the unused point."""
    pts = np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [0.25, 0.25], [0.25, 0.25], [0.25, 0.25]])
    tris = np.array([[0, 1, 2]])
    report = verify(pts, tris)
    assert report.valid and report.unused_points == [3] and report.duplicate_points == [[4, 3], [5, 3]]
    assert o.unused_points(pts[:4], tris) == [3]
    assert report.exit_code == 1 and not report.delaunay
    r = repair(pts, tris)  # inserts the point once
    assert r.inserted_points == 1 and (r.triangles == 3).any() and not np.isin(r.triangles, [4, 5]).any()


def test_two_used_copies_stay_an_error():
    """A pinched ring: triangles meet at one point through two vertices."""
    pts = np.array([[0.0, 0.0], [2.0, 0.0], [1.0, 1.0], [2.0, 2.0], [0.0, 2.0], [1.0, 1.0]])
    tris = np.array([[0, 1, 2], [3, 4, 5]])
    report = verify(pts, tris)
    finding = next(f for f in report.findings if f.code == "duplicate_points")
    assert report.exit_code == 3 and finding.severity == "error" and finding.vertices == [2, 5]
    assert "--merge-duplicates" in finding.message


def run_cli(*args):
    from click.testing import CliRunner

    result = CliRunner().invoke(main, list(args))
    return result.exit_code, result.stdout, result.stderr


def test_cli_unused_copy_and_seam(tmp_path):
    square = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 1 1 0\n"
    unused_copy = tmp_path / "copy.obj"
    unused_copy.write_text(square + "f 1 2 3\nf 1 3 4\n")
    code, out, err = run_cli("verify", "--format", "json", str(unused_copy))
    doc = json.loads(out)
    assert code == 0 and err == "" and doc["delaunay"] and doc["duplicate_points"] == [[4, 2]]
    assert doc["unused_points"] == [] and doc["exit_code"] == 0
    code, out, _ = run_cli("verify", str(unused_copy))
    assert code == 0 and "duplicate_points" in out and "DELAUNAY" in out
    seam = tmp_path / "seam.obj"
    seam.write_text(square + "f 1 2 5\nf 1 3 4\n")
    code, out, err = run_cli("verify", str(seam))
    assert code == 3 and "--merge-duplicates welds them" in err and len(err.splitlines()) == 1
    out_path = tmp_path / "out.obj"
    code, _, _ = run_cli("repair", str(unused_copy), str(out_path))
    assert code == 0
    code, out, _ = run_cli("verify", "--format", "json", str(out_path))
    assert code == 0 and json.loads(out)["duplicate_points"] == [[4, 2]] and json.loads(out)["points"] == 5


def test_height_field_copies_are_judged_in_the_xy_projection(tmp_path):
    """A terrain point repeated in xy with another height: one point of the checked plane, as --merge-duplicates sees it."""
    path = tmp_path / "terrain.obj"
    path.write_text("v 0 0 1\nv 1 0 2\nv 1 1 3\nv 0 1 4\nv 1 1 7\nf 1 2 3\nf 1 3 4\n")
    code, out, _ = run_cli("verify", "--format", "json", str(path))
    doc = json.loads(out)
    assert code == 0 and doc["projection"] == "height_field" and doc["duplicate_points"] == [[4, 2]]
    assert {f["code"]: f["severity"] for f in doc["findings"]} == {"height_field": "info", "duplicate_points": "info"}
    code, out, _ = run_cli("verify", "--format", "json", "--merge-duplicates", str(path))
    assert code == 0 and json.loads(out)["delaunay"]
