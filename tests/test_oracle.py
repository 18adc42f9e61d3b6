"""Tests of the independent oracle and of the mesh generators (no delcheck here)."""

from __future__ import annotations

from fractions import Fraction

import meshgen as mg
import meshio
import numpy as np
import oracle as o
import pytest
from hypothesis import assume, given
from hypothesis import strategies as st

# --------------------------------------------------------------------------
# predicates


def test_orient_signs():
    assert o.orient((0, 0), (1, 0), (0, 1)) == 1
    assert o.orient((0, 0), (0, 1), (1, 0)) == -1
    assert o.orient((0, 0), (1, 1), (2, 2)) == 0
    # exactly collinear in float, though not "nice" numbers
    assert o.orient((0.1, 0.1), (0.2, 0.2), (0.30000000000000004, 0.30000000000000004)) == 0
    assert o.orient((0.0, 0.0), (0.1, 0.2), (0.2, 0.4)) == 0  # 0.2 == 2*0.1 and 0.4 == 2*0.2 exactly


def test_incircle_signs():
    a, b, c = (0, 0), (1, 0), (0, 1)  # CCW, circle centre (0.5, 0.5)
    assert o.incircle(a, b, c, (0.5, 0.5)) == 1
    assert o.incircle(a, b, c, (1, 1)) == 0  # cocircular
    assert o.incircle(a, b, c, (2, 2)) == -1
    # clockwise order reverses the sign
    assert o.incircle(a, c, b, (0.5, 0.5)) == -1


def test_incircle_tiny_perturbation_is_seen():
    # (1, 1 + 2**-52) is just outside the circle of the unit square's corners
    a, b, c = (0.0, 0.0), (1.0, 0.0), (0.0, 1.0)
    assert o.incircle(a, b, c, (1.0, 1.0 + 2.0**-52)) == -1
    assert o.incircle(a, b, c, (1.0, 1.0 - 2.0**-53)) == 1


def _fraction_incircle(a, b, c, d):
    # a second, independent formula: |d - centre|^2 vs r^2 with the exact circumcentre
    (ax, ay), (bx, by), (cx, cy), (dx, dy) = [tuple(Fraction(float(v)) for v in p) for p in (a, b, c, d)]
    D = 2 * (ax * (by - cy) + bx * (cy - ay) + cx * (ay - by))
    ux = ((ax * ax + ay * ay) * (by - cy) + (bx * bx + by * by) * (cy - ay) + (cx * cx + cy * cy) * (ay - by)) / D
    uy = ((ax * ax + ay * ay) * (cx - bx) + (bx * bx + by * by) * (ax - cx) + (cx * cx + cy * cy) * (bx - ax)) / D
    r2 = (ax - ux) ** 2 + (ay - uy) ** 2
    s = o.sign(r2 - ((dx - ux) ** 2 + (dy - uy) ** 2))
    return s if D > 0 else -s


coord = st.one_of(
    st.floats(-1e6, 1e6, allow_nan=False, allow_infinity=False),
    st.integers(-5, 5).map(float),
    st.sampled_from([0.1, 0.2, 0.3, 1 / 3, 1e-300, -1e-300, 1e300, 2.0**-1074, 0.5]),
)
point = st.tuples(coord, coord)


@given(point, point, point, point)
def test_incircle_matches_circumcentre_formula(a, b, c, d):
    assume(o.orient(a, b, c) != 0)
    assert o.incircle(a, b, c, d) == _fraction_incircle(a, b, c, d)


@given(st.lists(point, min_size=4, max_size=4))
def test_integer_scaling_preserves_signs(pts):
    P = o._integer_points(pts)
    a, b, c, d = pts
    assert o._orient(P[0], P[1], P[2]) == o.orient(a, b, c)
    assert o._incircle(*P) == o.incircle(a, b, c, d)


# --------------------------------------------------------------------------
# local / global criteria on known cases


def test_square_is_cocircular_and_delaunay(square):
    pts, tris = square
    assert o.non_delaunay_edges(pts, tris) == []
    assert o.cocircular_edges(pts, tris) == 1
    assert o.is_delaunay(pts, tris)
    assert o.is_delaunay_global(pts, tris)
    # either diagonal is Delaunay
    assert o.is_delaunay(pts, [(0, 1, 3), (1, 2, 3)])


def test_kite_flipped_is_not_delaunay(kite):
    pts, tris = kite
    assert o.non_delaunay_edges(pts, tris) == [((0, 2), (1, 3))]
    assert o.cocircular_edges(pts, tris) == 0
    assert not o.is_delaunay(pts, tris)
    assert not o.is_delaunay_global(pts, tris)
    good = [(0, 1, 3), (1, 2, 3)]
    assert o.non_delaunay_edges(pts, good) == []
    assert o.is_delaunay(pts, good) and o.is_delaunay_global(pts, good)


def test_orientation_of_input_triangles_does_not_matter(kite):
    pts, tris = kite
    cw = [tuple(reversed(t)) for t in tris.tolist()]
    assert o.non_delaunay_edges(pts, cw) == o.non_delaunay_edges(pts, tris)


def test_degenerate_triangle_raises():
    with pytest.raises(ValueError):
        o.non_delaunay_edges([(0, 0), (1, 1), (2, 2), (0, 1)], [(0, 1, 2), (0, 1, 3)])


def test_fixed_edges_are_skipped(kite):
    pts, tris = kite
    assert o.non_delaunay_edges(pts, tris, fixed=[(2, 0)]) == []
    assert o.cocircular_edges(pts, tris, fixed=np.array([[0, 2]])) == 0


def test_unused_point_inside_breaks_global_but_not_local(square):
    pts, tris = square
    pts = np.vstack([pts, [[0.5, 0.25]]])
    assert o.unused_points(pts, tris) == [4]
    assert o.non_delaunay_edges(pts, tris) == []
    assert not o.is_delaunay_global(pts, tris)
    assert not o.is_delaunay(pts, tris)


def test_unused_far_point_is_not_in_any_circle(square):
    pts, tris = square
    pts = np.vstack([pts, [[10.0, 10.0]]])
    assert o.is_delaunay_global(pts, tris)  # empty circles...
    assert not o.is_convex_hull_boundary(pts, tris)  # ...but not the hull
    assert not o.is_delaunay(pts, tris)


def test_duplicate_point_is_unused(square):
    pts, tris = square
    pts = np.vstack([pts, pts[:1]])
    assert o.unused_points(pts, tris) == [4]
    assert o.is_convex_hull_boundary(pts, tris)
    assert o.is_delaunay_global(pts, tris)  # on, not strictly inside
    assert not o.is_delaunay(pts, tris)


# --------------------------------------------------------------------------
# convex hull


def test_hull_with_collinear_points():
    pts, tris = mg.grid(4, 3, 1.0, seed=0)
    hull = o.convex_hull_edges(pts)
    assert len(hull) == 2 * 3 + 2 * 2
    assert o.is_convex_hull_boundary(pts, tris)


def test_hull_missing_collinear_point():
    # triangle (0,0) (2,0) (1,2) with (1,0) on the bottom edge but not used
    pts = [(0, 0), (2, 0), (1, 2), (1, 0)]
    assert not o.is_convex_hull_boundary(pts, [(0, 1, 2)])
    assert o.is_convex_hull_boundary(pts, [(0, 3, 2), (3, 1, 2)])


def test_hull_non_convex_boundary():
    pts, tris, _ = mg.l_shape()
    assert not o.is_convex_hull_boundary(pts, tris)
    pts, tris, _ = mg.square_with_hole()
    assert not o.is_convex_hull_boundary(pts, tris)


def test_hull_collinear_point_after_start():
    # regression: gift wrapping must not stop at a point behind a collinear run
    pts = [(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.5, 0.0)]
    assert len(o.convex_hull_edges(pts)) == 4
    assert o.is_convex_hull_boundary(pts, [(0, 3, 2), (3, 1, 2)])


def test_hull_all_collinear_raises():
    with pytest.raises(ValueError):
        o.convex_hull_edges([(0, 0), (1, 1), (2, 2)])


def _brute_hull_check(pts):
    hull = o.convex_hull_edges(pts)
    P = sorted(set(map(tuple, o.exact_points(pts))))
    # O(n^3) definition: pq is a hull edge iff all points are on one closed side,
    # at least one strictly, and no point is strictly between p and q.
    brute = set()
    for i, p in enumerate(P):
        for q in P[i + 1 :]:
            s = {o._orient(p, q, r) for r in P}
            if (
                (s <= {0, 1} or s <= {0, -1})
                and s != {0}
                and not any(o._orient(p, q, r) == 0 and o._between(p, q, r) for r in P)
            ):
                brute.add(frozenset((p, q)))
    assert hull == brute


def test_hull_brute_force_cross_check():
    rng = np.random.default_rng(7)
    _brute_hull_check(rng.integers(0, 6, size=(40, 2)).astype(float))


@given(st.lists(st.tuples(st.integers(0, 4), st.integers(0, 4)), min_size=3, max_size=14))
def test_hull_brute_force_property(pts):
    pts = [tuple(map(float, p)) for p in pts]
    assume(_not_collinear(pts))
    _brute_hull_check(pts)


# --------------------------------------------------------------------------
# reference triangulations are Delaunay


@pytest.mark.parametrize("seed", range(4))
def test_scipy_random_is_delaunay(seed):
    pts, tris = mg.random_delaunay(120, seed)
    assert o.non_delaunay_edges(pts, tris) == []
    assert o.is_delaunay(pts, tris)
    assert o.is_delaunay_global(pts, tris)


@pytest.mark.parametrize("seed", range(3))
def test_triangle_random_is_delaunay(seed):
    pts = mg.random_points(120, seed)
    verts, tris = mg.triangle_delaunay(pts)
    np.testing.assert_array_equal(verts, pts)
    assert o.is_delaunay(verts, tris) and o.is_delaunay_global(verts, tris)


def test_triangle_integer_grid_is_delaunay():
    pts, _ = mg.grid(7, 6, 1.0)
    verts, tris = mg.triangle_delaunay(pts)
    assert o.is_delaunay(verts, tris)
    assert o.cocircular_edges(verts, tris) == 6 * 5  # one diagonal per cell


@pytest.mark.parametrize("seed", range(4))
def test_delaunay_lemma_on_perturbed(seed):
    pts, tris = mg.random_delaunay(40, seed)
    for k in (0, 1, 3, 10):
        t = mg.perturbed(pts, tris, k, seed + 100)
        assert o.is_delaunay(pts, t) == o.is_delaunay_global(pts, t)
        if k:
            assert o.non_delaunay_edges(pts, t)  # a flip of a Delaunay edge in general position


# --------------------------------------------------------------------------
# generators return valid CCW manifold meshes


def _convex_generators():
    yield "random_delaunay", mg.random_delaunay(80, 1)
    p = mg.random_points(80, 2)
    yield "triangle_delaunay", mg.triangle_delaunay(p)
    p, t = mg.random_delaunay(80, 3)
    yield "perturbed", (p, mg.perturbed(p, t, 25, 4))
    for s in (1 / 10, 1 / 29, 1 / 8, 2.0**-20):
        yield f"grid_{s}", mg.grid(9, 7, s, seed=5)
    yield "grid_div10", mg.grid(9, 7, divisor=10, seed=5)
    yield "jittered_grid", mg.jittered_grid(9, 8, 1e-6, 6)
    yield "ring_center", mg.ring_delaunay(24, 7)
    yield "rings", mg.ring_delaunay(24, 8, with_center=False, rings=3)
    p = mg.random_points(60, 9)
    yield "sweep", (p, mg.sweep_triangulation(p))
    p, _ = mg.grid(6, 5, 0.1)
    yield "sweep_grid", (p, mg.sweep_triangulation(p))
    p, t = mg.terrain(60, 10)
    yield "terrain", (p, t)


CONVEX = list(_convex_generators())


@pytest.mark.parametrize("name,mesh", CONVEX, ids=[c[0] for c in CONVEX])
def test_generator_valid_convex(name, mesh):
    pts, tris = mesh
    assert pts.dtype == np.float64 and pts.ndim == 2 and pts.shape[1] in (2, 3)
    assert tris.dtype == np.int64 and tris.shape[1] == 3
    assert o.mesh_problems(pts, tris) == []
    assert o.area2(pts, tris) == o.hull_area2(pts)  # all CCW, covers the hull exactly
    assert o.is_convex_hull_boundary(pts, tris)
    assert o.unused_points(pts, tris) == []


@pytest.mark.parametrize("gen,area2", [(mg.l_shape, 6), (mg.square_with_hole, 16)])
def test_generator_valid_pslg(gen, area2):
    pts, tris, segs = gen()
    assert o.mesh_problems(pts, tris) == []
    assert o.area2(pts, tris) == area2
    assert o.unused_points(pts, tris) == []
    # every segment is an edge of the mesh, and every boundary edge is a segment
    edges = set(
        map(tuple, np.sort(np.concatenate([tris[:, [0, 1]], tris[:, [1, 2]], tris[:, [2, 0]]]), axis=1).tolist())
    )
    segset = set(map(tuple, segs.tolist()))
    assert segset <= edges
    assert set(o.boundary_edges(tris)) <= segset
    # Triangle's output is a constrained Delaunay triangulation
    assert o.non_delaunay_edges(pts, tris, fixed=segs) == []
    assert not o.is_convex_hull_boundary(pts, tris)


def test_grid_diagonals_are_exactly_cocircular():
    # every cell is an exact axis-aligned rectangle of floats, whatever the scale
    for s in (1 / 10, 1 / 29, 1 / 8, 2.0**-20):
        pts, tris = mg.grid(8, 6, s, seed=1)
        assert o.cocircular_edges(pts, tris) == 7 * 5
        assert o.non_delaunay_edges(pts, tris) == []


def test_rotated_grid_is_mixed():
    pts, tris = mg.grid(12, 9, 0.1, seed=1, rotation=0.3)
    assert o.mesh_problems(pts, tris) == []
    nd = o.non_delaunay_edges(pts, tris)
    cc = o.cocircular_edges(pts, tris)
    assert 0 < len(nd) < 11 * 8 and cc < 11 * 8


def test_perturbed_respects_fixed_and_keeps_validity():
    pts, tris, segs = mg.l_shape()
    t = mg.perturbed(pts, tris, 30, 1, fixed=segs)
    assert o.mesh_problems(pts, t) == []
    assert o.area2(pts, t) == 6
    edges = set(map(tuple, np.sort(np.concatenate([t[:, [0, 1]], t[:, [1, 2]], t[:, [2, 0]]]), axis=1).tolist()))
    assert set(map(tuple, segs.tolist())) <= edges
    assert o.non_delaunay_edges(pts, t, fixed=segs)


def test_sweep_is_far_from_delaunay():
    p = mg.random_points(80, 11)
    t = mg.sweep_triangulation(p)
    assert len(o.non_delaunay_edges(p, t)) > 10


def test_flippable_edges_are_flippable():
    pts, tris = mg.random_delaunay(30, 12)
    fl = mg.flippable_edges(pts, tris)
    assert fl and set(fl) <= set(o.interior_edges(tris))


# --------------------------------------------------------------------------
# file writers round-trip exactly


@pytest.mark.parametrize("fmt", mg.FORMATS)
@pytest.mark.parametrize("dim", [2, 3])
def test_write_round_trip(tmp_path, fmt, dim):
    if dim == 2:
        pts, tris = mg.grid(5, 4, 0.1, seed=3)
    else:
        pts, tris = mg.terrain(30, 3)
    path = mg.write(tmp_path, pts, tris, fmt)
    m = meshio.read(path)
    got = np.asarray(m.points, dtype=np.float64)
    np.testing.assert_array_equal(got[:, :2], pts[:, :2])  # bit-exact
    if dim == 2:
        assert np.all(got[:, 2] == 0)
    else:
        np.testing.assert_array_equal(got[:, 2], pts[:, 2])
    cells = np.concatenate([c.data for c in m.cells if c.type == "triangle"])
    np.testing.assert_array_equal(cells, tris)


# --------------------------------------------------------------------------
# property tests of the oracle itself


small_int_points = st.lists(st.tuples(st.integers(0, 6), st.integers(0, 6)), min_size=3, max_size=30, unique=True)
# Triangle's exact arithmetic assumes no underflow: keep tiny magnitudes out.
unit = st.floats(0, 1, allow_nan=False).filter(lambda x: x == 0 or x > 1e-30)
float_points = st.lists(st.tuples(unit, unit), min_size=3, max_size=30, unique=True)


def _not_collinear(pts):
    return any(o.orient(pts[0], pts[1], r) != 0 for r in pts[2:])


@given(st.one_of(small_int_points, float_points))
def test_triangle_output_is_delaunay_property(pts):
    pts = [tuple(map(float, p)) for p in pts]
    assume(_not_collinear(pts))
    verts, tris = mg.triangle_delaunay(np.array(pts))
    assert o.mesh_problems(verts, tris) == []
    assert o.is_delaunay(verts, tris)
    assert o.is_delaunay_global(verts, tris)
    assert o.area2(verts, tris) == o.hull_area2(verts)


@given(st.one_of(small_int_points, float_points), st.integers(0, 10), st.integers(0, 2**16))
def test_lemma_and_sweep_property(pts, flips, seed):
    pts = np.array([tuple(map(float, p)) for p in pts])
    assume(_not_collinear(pts.tolist()))
    for t in (mg.sweep_triangulation(pts), mg.perturbed(*mg.triangle_delaunay(pts), flips, seed)):
        assert o.mesh_problems(pts, t) == []
        assert o.area2(pts, t) == o.hull_area2(pts)
        assert o.is_convex_hull_boundary(pts, t)
        assert o.is_delaunay(pts, t) == o.is_delaunay_global(pts, t)
