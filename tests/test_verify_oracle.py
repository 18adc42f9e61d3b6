"""delcheck against the independent brute-force oracle (tests/oracle.py).

Every test builds a mesh with tests/meshgen.py, asks delcheck, and compares
with the exact oracle: the set of non-Delaunay edges (exactly, with their
opposite vertices), the number of cocircular edges, the verdict, the unused
points and whether the boundary is the convex hull.
"""

from __future__ import annotations

import json
import math

import meshgen as mg
import numpy as np
import oracle as o
import pytest
from hypothesis import assume, given
from hypothesis import strategies as st

from delcheck import verify, verify_file

# --------------------------------------------------------------------------
# the comparison


def _float_excess(pts, edge, opp):
    """Opposite angles' sum minus 180 degrees, in plain floats (for a sanity check)."""
    i, j = edge

    def angle(k):
        u, v = pts[i] - pts[k], pts[j] - pts[k]
        u, v = u / np.abs(u).max(), v / np.abs(v).max()  # scale-free: no underflow or overflow
        return math.degrees(math.atan2(abs(u[0] * v[1] - u[1] * v[0]), u[0] * v[0] + u[1] * v[1]))

    return angle(opp[0]) + angle(opp[1]) - 180.0


def expected(pts, tris, mode="delaunay", lines=None):
    pts = np.asarray(pts, dtype=np.float64)[:, :2]
    fixed = None if mode == "delaunay" or lines is None else lines
    nd = o.non_delaunay_edges(pts, tris, fixed=fixed)
    unused = o.unused_points(pts, tris)
    hull = o.is_convex_hull_boundary(pts, tris)
    if mode == "delaunay":
        delaunay = not nd and not unused and hull
    else:
        delaunay = not nd and not unused
    return {
        "non_delaunay_edges": nd,
        "cocircular_edges": o.cocircular_edges(pts, tris, fixed=fixed),
        "unused_points": unused,
        "boundary_is_convex_hull": hull,
        "delaunay": delaunay,
    }


def got(report):
    return {
        "non_delaunay_edges": [(tuple(d["edge"]), tuple(d["opposite"])) for d in report.non_delaunay_edges],
        "cocircular_edges": report.cocircular_edges,
        "unused_points": list(report.unused_points),
        "boundary_is_convex_hull": report.boundary_is_convex_hull,
        "delaunay": report.delaunay,
    }


def check(report, pts, tris, mode="delaunay", lines=None, angles=True):
    """Assert that delcheck's report agrees with the oracle exactly.

    ``angles=False`` skips the float sanity check of ``angle_excess_deg``
    (tested on its own in test_angle_excess_is_scale_free).
    """
    pts = np.asarray(pts, dtype=np.float64)
    assert report.valid, [(f.code, f.severity) for f in report.findings]
    exp = expected(pts, tris, mode, lines)
    g = got(report)
    assert g == exp
    assert report.exit_code == (0 if exp["delaunay"] else 1)
    edges = [d["edge"] for d in report.non_delaunay_edges]
    assert edges == sorted(edges) and all(e[0] < e[1] for e in edges)
    for d in report.non_delaunay_edges if angles else ():
        x = d["angle_excess_deg"]
        assert isinstance(x, float) and x > -1e-9
        assert abs(x - _float_excess(pts[:, :2], d["edge"], d["opposite"])) < 1e-6
    if angles:
        json.dumps(report.to_dict(), allow_nan=False)  # strict JSON: no NaN or infinity
    return exp


def run(pts, tris, mode="delaunay", lines=None, angles=True, **kw):
    pts = np.asarray(pts, dtype=np.float64)
    r = verify(pts[:, :2], tris, lines, mode=mode, **kw)
    return check(r, pts, tris, mode, lines, angles=angles)


# --------------------------------------------------------------------------
# reference Delaunay triangulations and perturbations


@pytest.mark.parametrize("n,seed", [(10, 0), (60, 1), (300, 2)])
def test_scipy_random_delaunay(n, seed):
    pts, tris = mg.random_delaunay(n, seed)
    assert run(pts, tris)["delaunay"]


def test_scipy_random_delaunay_wide_range():
    pts, tris = mg.random_delaunay(80, 3, lo=-1e6, hi=1e6)
    assert run(pts, tris)["delaunay"]
    pts, tris = mg.random_delaunay(80, 4, lo=1e-7, hi=2e-7)
    run(pts, tris)


@pytest.mark.parametrize("seed", range(2))
def test_triangle_random_delaunay(seed):
    verts, tris = mg.triangle_delaunay(mg.random_points(150, seed + 10))
    assert run(verts, tris)["delaunay"]


@pytest.mark.parametrize("flips", [1, 5, 40])
@pytest.mark.parametrize("seed", range(2))
def test_perturbed(flips, seed):
    pts, tris = mg.random_delaunay(100, seed)
    t = mg.perturbed(pts, tris, flips, seed + 7)
    exp = run(pts, t)
    assert exp["non_delaunay_edges"] and not exp["delaunay"]


def test_sweep_triangulation():
    pts = mg.random_points(120, 5)
    exp = run(pts, mg.sweep_triangulation(pts))
    assert len(exp["non_delaunay_edges"]) > 10


# --------------------------------------------------------------------------
# grids: exact cocircularity, with coordinates that are not exact decimals


GRIDS = [
    ("tenth", dict(scale=1 / 10)),
    ("div10", dict(divisor=10)),
    ("div29", dict(divisor=29)),
    ("29th", dict(scale=1 / 29)),
    ("eighth", dict(scale=1 / 8)),
    ("dyadic20", dict(scale=2.0**-20)),
    ("unit", dict(scale=1.0)),
]


@pytest.mark.parametrize("name,kw", GRIDS, ids=[g[0] for g in GRIDS])
def test_grid(name, kw):
    pts, tris = mg.grid(15, 12, seed=3, **kw)
    exp = run(pts, tris)
    assert exp["delaunay"] and exp["cocircular_edges"] == 14 * 11


@pytest.mark.parametrize("name,kw", GRIDS[:4], ids=[g[0] for g in GRIDS[:4]])
def test_grid_perturbed(name, kw):
    pts, tris = mg.grid(12, 10, seed=4, **kw)
    run(pts, mg.perturbed(pts, tris, 25, 5))


@pytest.mark.parametrize("rotation", [0.3, 1.0, math.pi / 6])
def test_rotated_grid(rotation):
    pts, tris = mg.grid(14, 11, 0.1, seed=6, rotation=rotation)
    exp = run(pts, tris)
    assert exp["non_delaunay_edges"] and not exp["delaunay"]


def _naive_incircle_signs(pts, tris):
    """Plain float64 in-circle sign for every interior edge, keyed like the oracle."""
    out = {}
    emap = {}
    for t in tris:
        for k in range(3):
            u, v, w = int(t[k]), int(t[(k + 1) % 3]), int(t[(k + 2) % 3])
            emap.setdefault((min(u, v), max(u, v)), []).append((t, w))
    for e, inc in emap.items():
        if len(inc) != 2:
            continue
        (t1, _k), (_t2, l) = inc
        a, b, c = pts[t1[0]], pts[t1[1]], pts[t1[2]]
        d = pts[l]
        adx, ady = a - d
        bdx, bdy = b - d
        cdx, cdy = c - d
        det = (
            (adx * adx + ady * ady) * (bdx * cdy - bdy * cdx)
            - (bdx * bdx + bdy * bdy) * (adx * cdy - ady * cdx)
            + (cdx * cdx + cdy * cdy) * (adx * bdy - ady * bdx)
        )
        out[e] = int(np.sign(det))
    return out


def test_tenth_grid_naive_float_is_wrong_delcheck_is_exact():
    pts, tris = mg.grid(30, 30, seed=1, divisor=10)
    naive = _naive_incircle_signs(pts, tris)
    exact = {e: s for e, _kl, s in o._local_tests(pts, tris, None)}
    misreported = [e for e in exact if naive[e] != exact[e]]
    naive_non_delaunay = [e for e, s in naive.items() if s > 0]
    # The naive test is wrong on many diagonals (the truth: all exactly cocircular)...
    assert len(misreported) > 50
    assert len(naive_non_delaunay) > 50
    assert all(exact[e] == 0 for e in naive_non_delaunay)
    # ...while delcheck agrees with the oracle exactly.
    exp = run(pts, tris)
    assert exp["non_delaunay_edges"] == [] and exp["cocircular_edges"] == 29 * 29


def test_rotated_tenth_grid_naive_float_is_wrong_delcheck_is_exact():
    pts, tris = mg.grid(20, 20, 0.1, seed=2, rotation=0.3)
    naive = _naive_incircle_signs(pts, tris)
    exact = {e: s for e, _kl, s in o._local_tests(pts, tris, None)}
    assert sum(naive[e] != exact[e] for e in exact) > 10
    run(pts, tris)


@pytest.mark.parametrize("jitter", [1e-15, 1e-11, 1e-10, 1e-9, 1e-6, 1e-4])
@pytest.mark.parametrize("seed", range(2))
def test_scipy_jittered_grid(jitter, seed):
    # Qhull's answer on nearly degenerate input is often not exactly Delaunay
    pts, tris = mg.jittered_grid(14, 13, jitter, seed, scale=0.1)
    assert o.mesh_problems(pts, tris) == []
    run(pts, tris)


def test_scipy_jittered_grid_invalid_output_is_detected():
    # at this jitter Qhull returns overlapping triangles: the oracle and delcheck agree it is invalid
    pts, tris = mg.jittered_grid(14, 13, 1e-13, 8, scale=0.1)
    assert o.mesh_problems(pts, tris)
    r = verify(pts, tris)
    assert not r.valid and r.exit_code == 3 and not r.delaunay
    assert any(f.severity == "error" for f in r.findings)


# --------------------------------------------------------------------------
# near-cocircular sets


@pytest.mark.parametrize("n", [8, 40, 101])
def test_ring_with_center(n):
    pts, tris = mg.ring_delaunay(n, n)
    run(pts, tris)


@pytest.mark.parametrize("n,rings", [(12, 1), (40, 1), (30, 3)])
def test_rings_without_center(n, rings):
    pts, tris = mg.ring_delaunay(n, n + rings, with_center=False, rings=rings)
    run(pts, tris)


def test_ring_perturbed():
    pts, tris = mg.ring_delaunay(30, 9, with_center=False, rings=2)
    run(pts, mg.perturbed(pts, tris, 15, 1))


def test_ring_fan_from_boundary_point():
    # 64 points on a circle, fanned from point 0: every edge is nearly cocircular
    pts = mg.circle_points(64, with_center=False, phase=0.1)
    tris = mg.ccw(pts, [(0, i, i + 1) for i in range(1, 63)])
    run(pts, tris)


def test_exact_lattice_circle():
    # the 12 integer points of x^2 + y^2 = 25: every quad exactly cocircular
    ring = [(3, 4), (4, 3), (5, 0), (4, -3), (3, -4), (0, -5), (-3, -4), (-4, -3), (-5, 0), (-4, 3), (-3, 4), (0, 5)]
    pts = np.array(ring, dtype=np.float64)
    tris = mg.sweep_triangulation(pts)
    exp = run(pts, tris)
    assert exp["delaunay"] and exp["cocircular_edges"] == len(tris) - 1


# --------------------------------------------------------------------------
# the exact grids with one coordinate nudged by one ulp: every quad there is
# exactly cocircular, so "0 when the float filter is unsure" passes them by
# accident; one ulp either way makes the exact answer differ from 0 (oracle).

ULP_DIRECTIONS = [math.inf, -math.inf]


def nudged(pts, index, axis, toward):
    """A copy of ``pts`` with coordinate ``axis`` of point ``index`` moved one ulp toward ``toward``."""
    pts = np.array(pts, dtype=np.float64)
    pts[index, axis] = math.nextafter(pts[index, axis], toward)
    return pts


def assert_not_all_cocircular_near(pts, tris, index):
    """The oracle: some in-circle test through point ``index`` is no longer exactly 0."""
    tests = [s for (i, j), (k, l), s in o._local_tests(pts, tris, None) if index in (i, j, k, l)]
    assert tests and any(s != 0 for s in tests)


@pytest.mark.parametrize("axis,toward", [(0, math.inf), (1, -math.inf)], ids=["x-up", "y-down"])
@pytest.mark.parametrize("name,kw", GRIDS, ids=[g[0] for g in GRIDS])
def test_nudged_grid(name, kw, axis, toward):
    pts, tris = mg.grid(9, 7, seed=3, **kw)
    index = 3 * 9 + 4  # an interior point
    pts = nudged(pts, index, axis, toward)
    assert_not_all_cocircular_near(pts, tris, index)
    exp = run(pts, tris)
    assert exp["cocircular_edges"] < 8 * 6


@pytest.mark.parametrize("toward", ULP_DIRECTIONS, ids=["up", "down"])
@pytest.mark.parametrize("name,kw", GRIDS[:4], ids=[g[0] for g in GRIDS[:4]])
def test_nudged_grid_perturbed(name, kw, toward):
    pts, tris = mg.grid(9, 8, seed=4, **kw)
    index = 4 * 9 + 4
    pts = nudged(pts, index, 0, toward)
    tris = mg.perturbed(pts, tris, 25, 5)
    assert_not_all_cocircular_near(pts, tris, index)
    run(pts, tris)


@pytest.mark.parametrize("toward", ULP_DIRECTIONS, ids=["up", "down"])
def test_nudged_tenth_grid_naive_float_is_wrong_delcheck_is_exact(toward):
    pts, tris = mg.grid(15, 15, seed=1, divisor=10)
    index = 7 * 15 + 8
    pts = nudged(pts, index, 1, toward)
    exact = {e: s for e, _kl, s in o._local_tests(pts, tris, None)}
    naive = _naive_incircle_signs(pts, tris)
    assert sum(naive[e] != exact[e] for e in exact) > 20
    assert_not_all_cocircular_near(pts, tris, index)
    exp = run(pts, tris)
    assert exp["cocircular_edges"] == sum(s == 0 for s in exact.values()) < 14 * 14


@pytest.mark.parametrize("toward", ULP_DIRECTIONS, ids=["up", "down"])
@pytest.mark.parametrize("index", [0, 4])
def test_nudged_exact_lattice_circle(index, toward):
    ring = [(3, 4), (4, 3), (5, 0), (4, -3), (3, -4), (0, -5), (-3, -4), (-4, -3), (-5, 0), (-4, 3), (-3, 4), (0, 5)]
    pts = nudged(np.array(ring, dtype=np.float64), index, 0, toward)
    tris = mg.sweep_triangulation(pts)
    assert_not_all_cocircular_near(pts, tris, index)
    exp = run(pts, tris)
    assert exp["cocircular_edges"] < len(tris) - 1


# --------------------------------------------------------------------------
# non-convex domains and constraints


@pytest.mark.parametrize("gen", [mg.l_shape, mg.square_with_hole])
def test_non_convex_default_mode(gen):
    pts, tris, segs = gen()
    exp = run(pts, tris)
    assert not exp["boundary_is_convex_hull"] and not exp["delaunay"]
    assert exp["non_delaunay_edges"] == []


@pytest.mark.parametrize("dent", [-0.5, "ulp in", "ulp out", 0.0], ids=["dented", "ulp-in", "ulp-out", "straight"])
@pytest.mark.parametrize("side", ["right", "left"])
def test_boundary_dent_keeps_its_direction_half_plane(side, dent):
    # A dent in a vertical side: the boundary's direction never leaves its half-plane
    # there, so only the turn test (not the winding count) tells the loop is concave.
    x = 3.0
    mid = {"ulp in": math.nextafter(x, -math.inf), "ulp out": math.nextafter(x, math.inf)}.get(dent)
    mid = x + dent if mid is None else mid
    pts = np.array([[0.0, 0.0], [3.0, 0.0], [mid, 1.5], [3.0, 3.0], [0.0, 3.0], [1.0, 1.4]])
    if side == "left":
        pts[:, 0] = 3.0 - pts[:, 0]
    tris = mg.ccw(pts, [(0, 1, 5), (1, 2, 5), (2, 3, 5), (3, 4, 5), (4, 0, 5)])
    exp = run(pts, tris)
    assert exp["boundary_is_convex_hull"] == (dent in ("ulp out", 0.0))


@pytest.mark.parametrize("gen", [mg.l_shape, mg.square_with_hole])
def test_non_convex_constrained_mode(gen):
    pts, tris, segs = gen()
    assert run(pts, tris, mode="constrained", lines=segs)["delaunay"]
    assert run(pts, tris, mode="constrained")["delaunay"]  # all segments are boundary here


@pytest.mark.parametrize("gen", [mg.l_shape, mg.square_with_hole])
def test_non_convex_constrained_perturbed(gen):
    pts, tris, segs = gen()
    t = mg.perturbed(pts, tris, 20, 3, fixed=segs)
    exp = run(pts, t, mode="constrained", lines=segs)
    assert exp["non_delaunay_edges"] and not exp["delaunay"]
    run(pts, t)


@pytest.mark.parametrize("seed", range(3))
def test_interior_constraint(seed):
    pts, tris, segs = mg.square_with_segments(seed)
    # in constrained mode the interior segments are fixed: Triangle's CDT passes
    exp = run(pts, tris, mode="constrained", lines=segs)
    assert exp["delaunay"]
    # in Delaunay mode they are ordinary edges, and some are not locally Delaunay
    exp = run(pts, tris)
    assert not exp["delaunay"]
    assert exp["non_delaunay_edges"]
    run(pts, mg.perturbed(pts, tris, 10, seed, fixed=segs), mode="constrained", lines=segs)


# --------------------------------------------------------------------------
# duplicates and invalid input


def test_duplicate_point_unused(square):
    pts, tris = square
    pts = np.vstack([pts, pts[2:3]])
    exp = expected(pts, tris)
    assert exp["unused_points"] == [4] and not exp["delaunay"]
    r = verify(pts, tris)
    # The point set is a set (issue 11): the unused copy 4 is covered by vertex 2, an info finding,
    # and the verdict is the oracle's on the four distinct points.
    assert r.duplicate_points == [[4, 2]] and r.unused_points == []
    assert [(f.code, f.severity, f.vertices) for f in r.findings] == [("duplicate_points", "info", [4])]
    check(r, pts[:4], tris)
    r = verify(pts, tris, merge_duplicates=True)
    assert r.valid and r.delaunay and r.exit_code == 0 and r.cocircular_edges == 1


SMALL = {
    "unused_inside": ([(0, 0), (2, 0), (1, 2), (1, 0.5)], [(0, 1, 2)]),
    "unused_outside": ([(0, 0), (2, 0), (1, 2), (5, 5)], [(0, 1, 2)]),
    "collinear_boundary_split": ([(0, 0), (2, 0), (1, 2), (1, 0)], [(0, 3, 2), (3, 1, 2)]),
    "boundary_point_1e-17_inside": ([(0, 0), (2, 0), (1, 2), (1, 1e-17)], [(0, 3, 2), (3, 1, 2)]),
    "boundary_point_1e-300_outside": ([(0, 0), (2, 0), (1, 2), (1, -1e-300)], [(0, 3, 2), (3, 1, 2)]),
    "cocircular_square": ([(0, 0), (1, 0), (1, 1), (0, 1)], [(0, 1, 2), (0, 2, 3)]),
    "kite": ([(0, 0), (4, -1), (8, 0), (4, 1)], [(0, 1, 2), (0, 2, 3)]),
}


@pytest.mark.parametrize("name", SMALL)
def test_small_cases(name):
    pts, tris = SMALL[name]
    run(np.array(pts, dtype=np.float64), np.array(tris))


def test_unused_point_on_hull_edge_is_unused_not_a_boundary_problem():
    # (1, 0) lies on the hull edge (0,0)-(2,0) but is unused. delcheck's
    # boundary_is_convex_hull is geometric: the triangles cover exactly conv(S)
    # (the README's definition); the point is reported as unused instead.
    pts = np.array([(0, 0), (2, 0), (1, 2), (1, 0)], dtype=np.float64)
    tris = np.array([(0, 1, 2)])
    assert o.area2(pts, tris) == o.hull_area2(pts)
    r = verify(pts, tris)
    assert not r.delaunay and r.unused_points == [3] and r.exit_code == 1
    assert r.boundary_is_convex_hull is True
    # Cutting the corner off is a boundary problem.
    pts2 = np.vstack([pts, [(1, -1)]])
    r = verify(pts2, tris)
    assert o.area2(pts2, tris) != o.hull_area2(pts2) and r.boundary_is_convex_hull is False


def test_merge_duplicates_welds_split_vertex():
    # the unit square's two triangles use different copies of vertex 2
    pts = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0], [1.0, 1.0]])
    tris = np.array([[0, 1, 2], [0, 4, 3]])
    r = verify(pts, tris, merge_duplicates=True)
    assert r.valid and r.delaunay and r.cocircular_edges == 1 and r.exit_code == 0


def test_degenerate_triangle_is_invalid():
    pts = np.array([[0.0, 0.0], [1.0, 1.0], [2.0, 2.0], [0.0, 1.0]])
    r = verify(pts, np.array([[0, 1, 2], [0, 1, 3]]))
    assert not r.valid and r.exit_code == 3
    assert any(f.severity == "error" for f in r.findings)


def test_overlapping_triangles_are_invalid():
    pts = np.array([[0.0, 0.0], [2.0, 0.0], [0.0, 2.0], [2.0, 2.0]])
    tris = np.array([[0, 1, 2], [0, 1, 3]])  # both on the same side of edge (0, 1)
    assert o.mesh_problems(pts, tris)
    r = verify(pts, tris)
    assert not r.valid and r.exit_code == 3


# --------------------------------------------------------------------------
# tolerance_deg


@pytest.mark.parametrize("seed", range(3))
def test_tolerance_keeps_exactly_the_edges_above_it(seed):
    pts, tris = mg.random_delaunay(120, seed)
    t = mg.perturbed(pts, tris, 40, seed)
    nd = o.non_delaunay_edges(pts, t)
    excess = {e: _float_excess(pts, e, kl) for e, kl in nd}
    for tol in (0.5, 5.0, 30.0):
        assume_far = all(abs(x - tol) > 1e-6 for x in excess.values())
        assert assume_far
        r = verify(pts, t, tolerance_deg=tol)
        kept = [(tuple(d["edge"]), tuple(d["opposite"])) for d in r.non_delaunay_edges]
        assert kept == [(e, kl) for e, kl in nd if excess[e] > tol]
        assert r.delaunay == (not kept)


@pytest.mark.parametrize("scale", [1.0, 2.0**-500, 2.0**-900, 2.0**300, 2.0**1000])
def test_angle_excess_is_scale_free(scale):
    # a kite split along its long diagonal: opposite angles 2 * atan(4) each, excess ~123.855 degrees
    pts = np.array([[0.0, 0.0], [4.0, -1.0], [8.0, 0.0], [4.0, 1.0]]) * scale
    tris = np.array([[0, 1, 2], [0, 2, 3]])
    r = verify(pts, tris)
    assert [(d["edge"], d["opposite"]) for d in r.non_delaunay_edges] == [([0, 2], [1, 3])]
    true_excess = 4 * math.degrees(math.atan(4.0)) - 180
    assert abs(r.non_delaunay_edges[0]["angle_excess_deg"] - true_excess) < 1e-9
    json.dumps(r.to_dict(), allow_nan=False)
    # a 1 degree tolerance must not accept a 124 degree violation, whatever the scale
    r = verify(pts, tris, tolerance_deg=1.0)
    assert not r.delaunay and len(r.non_delaunay_edges) == 1


# --------------------------------------------------------------------------
# through files, in every first-class format


def _file_meshes():
    yield "random", mg.random_delaunay(60, 21)
    p, t = mg.random_delaunay(60, 22)
    yield "perturbed", (p, mg.perturbed(p, t, 10, 1))
    yield "grid_tenth", mg.grid(10, 8, seed=2, divisor=10)
    yield "ring", mg.ring_delaunay(30, 3, with_center=False, rings=2)
    p, t, _s = mg.l_shape()
    yield "l_shape", (p, t)
    yield "terrain", mg.terrain(80, 4)
    p, t = mg.terrain(80, 5)
    yield "terrain_perturbed", (p, mg.perturbed(p, t, 12, 2))


FILE_MESHES = list(_file_meshes())


@pytest.mark.parametrize("fmt", mg.FORMATS)
@pytest.mark.parametrize("name,mesh", FILE_MESHES, ids=[m[0] for m in FILE_MESHES])
def test_files(tmp_path, fmt, name, mesh):
    pts, tris = mesh
    path = mg.write(tmp_path, pts, tris, fmt)
    r = verify_file(path)
    check(r, pts, tris)


@pytest.mark.parametrize("fmt", mg.FORMATS)
def test_file_constrained_mode(tmp_path, fmt):
    pts, tris, _segs = mg.square_with_hole()
    t = mg.perturbed(pts, tris, 15, 4, fixed=_segs)
    path = mg.write(tmp_path, pts, t, fmt)
    # without line cells in the file only the boundary is fixed
    check(verify_file(path, mode="constrained"), pts, t, mode="constrained")


# --------------------------------------------------------------------------
# property tests


_unit = st.floats(0, 1, allow_nan=False).filter(lambda x: x == 0 or x > 1e-30)
_float_sets = st.lists(st.tuples(_unit, _unit), min_size=3, max_size=40, unique=True)
_int_sets = st.lists(st.tuples(st.integers(0, 7), st.integers(0, 7)), min_size=3, max_size=40, unique=True)
_LATTICE_25 = [(3, 4), (4, 3), (5, 0), (4, -3), (3, -4), (0, -5), (-3, -4), (-4, -3), (-5, 0), (-4, 3), (-3, 4), (0, 5)]


@st.composite
def _ring_sets(draw):
    """Exactly cocircular lattice points (radius 5), maybe scaled by a non-dyadic factor, plus extras."""
    ring = draw(st.lists(st.sampled_from(_LATTICE_25), min_size=3, max_size=12, unique=True))
    extra = draw(st.lists(st.tuples(st.integers(-6, 6), st.integers(-6, 6)), max_size=6))
    scale = draw(st.sampled_from([1.0, 0.1, 1 / 3, 2.0**-30, 1e5]))
    shift = draw(st.sampled_from([(0.0, 0.0), (0.5, 0.25), (1e3, -7.0)]))
    pts = sorted(set(ring + extra))
    return [(x * scale + shift[0], y * scale + shift[1]) for x, y in pts]


@st.composite
def _near_ring_sets(draw):
    n = draw(st.integers(5, 40))
    phase = draw(st.floats(0, 2 * math.pi))
    pts = mg.circle_points(n, phase=phase, with_center=draw(st.booleans()))
    return [tuple(p) for p in pts]


point_sets = st.one_of(_float_sets, _int_sets, _ring_sets(), _near_ring_sets())


def _usable(pts):
    pts = [tuple(map(float, p)) for p in pts]
    if len(set(pts)) != len(pts) or len(pts) < 3:
        return None
    if all(o.orient(pts[0], pts[1], r) == 0 for r in pts[2:]):
        return None
    return np.array(pts, dtype=np.float64)


@given(point_sets, st.integers(0, 15), st.integers(0, 2**16))
def test_property_triangle_then_flips(pts, flips, seed):
    pts = _usable(pts)
    assume(pts is not None)
    verts, tris = mg.triangle_delaunay(pts)
    assume(len(verts) == len(pts))
    exp = run(verts, tris)
    assert exp["delaunay"]
    run(verts, mg.perturbed(verts, tris, flips, seed))


@given(point_sets)
def test_property_sweep(pts):
    pts = _usable(pts)
    assume(pts is not None)
    run(pts, mg.sweep_triangulation(pts))


@given(point_sets, st.integers(0, 15), st.integers(0, 2**16), st.data())
def test_property_constrained_random_lines(pts, flips, seed, data):
    pts = _usable(pts)
    assume(pts is not None)
    verts, tris = mg.triangle_delaunay(pts)
    assume(len(verts) == len(pts))
    tris = mg.perturbed(verts, tris, flips, seed)
    interior = o.interior_edges(tris)
    assume(interior)
    lines = data.draw(st.lists(st.sampled_from(interior), unique=True, max_size=len(interior)))
    lines = np.array(lines, dtype=np.int64).reshape(-1, 2)
    run(verts, tris, mode="constrained", lines=lines)
    run(verts, tris, mode="constrained", lines=lines[:, ::-1])  # direction does not matter


@given(
    point_sets,
    st.integers(0, 10),
    st.integers(0, 2**16),
    st.sampled_from([2.0**-900, 2.0**-500, 2.0**300, 2.0**1000, 1e-250, 1e-150, 1e200, 3e300]),
)
def test_property_extreme_scales(pts, flips, seed, scale):
    # power-of-two scales keep the geometry exact; others move points: the oracle decides either way
    pts = _usable(pts)
    assume(pts is not None)
    verts, tris = mg.triangle_delaunay(pts)
    assume(len(verts) == len(pts))
    tris = mg.perturbed(verts, tris, flips, seed)
    scaled = verts * scale
    assume(np.all(np.isfinite(scaled)) and len({tuple(p) for p in scaled}) == len(scaled))
    # The float angle_excess_deg at extreme scales is tested on its own in
    # test_angle_excess_is_scale_free; here only the exact verdicts are compared. A RuntimeWarning
    # of delcheck's fails the test (pyproject's filterwarnings).
    if any(o.orient(*scaled[t]) <= 0 for t in tris):
        r = verify(scaled, tris)
        assert not r.valid and r.exit_code == 3
        return
    exp = run(scaled, tris, angles=False)
    if math.log2(scale).is_integer():
        assert got(verify(verts, tris)) == exp  # exact scaling changes nothing
