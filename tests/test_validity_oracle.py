"""delcheck.validity.validate against an independent brute-force validity oracle.

The oracle (:func:`oracle_validity`) imports nothing from delcheck. Every float
is turned into an exact rational with ``Fraction(float)``; all denominators are
powers of two, so multiplying by the largest one turns every coordinate into a
Python integer without changing any sign below (orientation and dot products
are homogeneous with a positive factor). It decides, pair of triangles by pair
of triangles, the definition of a valid planar triangulation:

* every triangle has three distinct, in-range corners and non-zero area;
* no two points have the same coordinates (two used copies of a point are an
  error in delcheck; unused copies are tests/test_repeated_points.py's);
* no two triangles' interiors intersect. Two convex polygons have disjoint
  interiors iff some edge line of one of them has the whole other polygon in
  its *closed* outer half-plane (separating axis theorem, 2D, in the weak
  form: the Minkowski difference's facet normals are the edge normals);
* no vertex of a triangle lies in the relative interior of an edge of another
  triangle (T-junction).

Two triangles satisfying the last two have an intersection that is empty, a
common vertex, or a common edge, so together these conditions say "simplicial
complex". A vertex strictly inside another triangle is already an interior
overlap; it is checked separately too, as a self-check of the oracle.

A closed bounding-box prefilter (exact: float comparisons are exact) skips
pairs that cannot meet at all.
"""

from __future__ import annotations

import os
from collections import Counter
from fractions import Fraction

import numpy as np
import pytest
from hypothesis import assume, event, given, settings
from hypothesis import strategies as st
from scipy.spatial import Delaunay, QhullError

from delcheck.validity import validate

# --------------------------------------------------------------------------
# the oracle (no delcheck below this line until the tests)


def exact_integer_points(points) -> list[tuple[int, int]]:
    """Coordinates scaled by one common power of two into exact integers."""
    F = [(Fraction(float(x)), Fraction(float(y))) for x, y in np.asarray(points, dtype=np.float64)[:, :2]]
    D = max([1] + [c.denominator for p in F for c in p])  # all powers of two: a common multiple
    out = []
    for x, y in F:
        X, Y = x * D, y * D
        assert X.denominator == 1 and Y.denominator == 1
        out.append((int(X), int(Y)))
    return out


def det(a, b, c) -> int:
    return (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])


def orient(a, b, c) -> int:
    d = det(a, b, c)
    return (d > 0) - (d < 0)


def dot(p, u, v) -> int:
    """(u - p) . (v - p)"""
    return (u[0] - p[0]) * (v[0] - p[0]) + (u[1] - p[1]) * (v[1] - p[1])


def in_open_segment(p, u, v) -> bool:
    """p lies in the relative interior of segment uv (u != v)."""
    return orient(u, v, p) == 0 and dot(u, p, v) > 0 and dot(v, p, u) > 0


def strictly_inside(p, T) -> bool:
    """p strictly inside the counter-clockwise triangle T."""
    return all(orient(T[k], T[(k + 1) % 3], p) > 0 for k in range(3))


def interiors_disjoint(A, B) -> bool:
    """A, B counter-clockwise triangles (lists of 3 integer points)."""
    for P, Q in ((A, B), (B, A)):
        for k in range(3):
            u, v = P[k], P[(k + 1) % 3]
            if all(orient(u, v, q) <= 0 for q in Q):
                return True
    return False


def oracle_validity(points, triangles) -> tuple[bool, str]:
    """(valid, reason) for a triangle list on points, by brute force."""
    P = exact_integer_points(points)
    n = len(P)
    tris = [tuple(int(i) for i in t) for t in np.asarray(triangles).reshape(-1, 3)]
    if not tris:
        return False, "no triangles"
    seen: dict[tuple[int, int], int] = {}
    for i, p in enumerate(P):
        if p in seen:
            return False, f"points {seen[p]} and {i} coincide"
        seen[p] = i
    ccw = []
    for ti, t in enumerate(tris):
        if any(v < 0 or v >= n for v in t):
            return False, f"triangle {ti} index out of range"
        if len(set(t)) != 3:
            return False, f"triangle {ti} repeats a vertex"
        a, b, c = t
        o = orient(P[a], P[b], P[c])
        if o == 0:
            return False, f"triangle {ti} {t} has zero area"
        ccw.append((a, b, c) if o > 0 else (a, c, b))
    corners = [[P[v] for v in t] for t in ccw]
    boxes = [(min(p[0] for p in T), max(p[0] for p in T), min(p[1] for p in T), max(p[1] for p in T)) for T in corners]
    order = sorted(range(len(ccw)), key=lambda i: boxes[i][0])
    for oi, i in enumerate(order):
        for j in order[oi + 1 :]:
            if boxes[j][0] > boxes[i][1]:
                break  # sorted by xmin: no later box reaches back into i's x-range
            if boxes[j][2] > boxes[i][3] or boxes[i][2] > boxes[j][3]:
                continue
            A, B = corners[i], corners[j]
            if not interiors_disjoint(A, B):
                return False, f"triangles {tris[i]} and {tris[j]} overlap"
            for (S, s_ids), (T, t_ids) in (((A, ccw[i]), (B, ccw[j])), ((B, ccw[j]), (A, ccw[i]))):
                for vid, p in zip(s_ids, S):
                    # self-check: a vertex strictly inside is an interior overlap
                    assert not strictly_inside(p, T)
                    for k in range(3):
                        if vid in (t_ids[k], t_ids[(k + 1) % 3]):
                            continue
                        if in_open_segment(p, T[k], T[(k + 1) % 3]):
                            return False, f"vertex {vid} lies inside edge {(t_ids[k], t_ids[(k + 1) % 3])}"
    return True, "valid"


def hull_area2(P) -> int:
    """Twice the area of the exact convex hull of integer points (monotone chain)."""
    pts = sorted(set(P))
    if len(pts) < 3:
        return 0

    def half(seq):
        chain = []
        for p in seq:
            while len(chain) >= 2 and orient(chain[-2], chain[-1], p) <= 0:
                chain.pop()
            chain.append(p)
        return chain

    hull = half(pts)[:-1] + half(pts[::-1])[:-1]
    return abs(
        sum(
            hull[k][0] * hull[(k + 1) % len(hull)][1] - hull[(k + 1) % len(hull)][0] * hull[k][1]
            for k in range(len(hull))
        )
    )


def oracle_covers_hull(points, triangles) -> bool:
    """For a valid triangulation: the union of the triangles is the convex hull of all points.

    The union lies in the hull and the interiors are disjoint, so the union is
    the whole (closed) hull iff the areas add up to the hull's area.
    """
    P = exact_integer_points(points)
    total = sum(abs(det(P[a], P[b], P[c])) for a, b, c in np.asarray(triangles).reshape(-1, 3).tolist())
    return total == hull_area2(P)


def oracle_unused(points, triangles) -> list[int]:
    used = set(np.asarray(triangles).reshape(-1).tolist())
    return [i for i in range(len(points)) if i not in used]


# --------------------------------------------------------------------------
# sanity of the oracle itself


TRI = [(0.0, 0.0), (4.0, 0.0), (0.0, 4.0)]


@pytest.mark.parametrize(
    "pts, tris, valid",
    [
        (TRI, [[0, 1, 2]], True),
        (TRI, [[0, 2, 1]], True),
        (TRI, [[0, 1, 2], [0, 2, 1]], False),  # the same triangle twice
        (TRI + [(1.0, 1.0), (2.0, 1.0), (1.0, 2.0)], [[0, 1, 2], [3, 4, 5]], False),  # nested
        (TRI + [(1.0, 1.0)], [[0, 1, 2], [0, 1, 3]], False),  # fold over edge 0-1
        (TRI + [(4.0, 4.0)], [[0, 1, 2], [1, 3, 2]], True),  # square
        (TRI + [(2.0, 0.0), (2.0, -1.0)], [[0, 1, 2], [0, 4, 3]], False),  # T-junction, vertex 3 on edge 0-1
        (TRI + [(2.0, 0.0), (2.0, -1.0), (4.0, -1.0)], [[0, 1, 2], [3, 4, 5]], False),  # T at vertex only
        (TRI + [(2.0, 0.0), (6.0, 0.0), (4.0, -4.0)], [[0, 1, 2], [3, 4, 5]], False),  # collinear edges overlap
        (TRI + [(4.0, -4.0), (0.0, -4.0)], [[0, 1, 2], [0, 3, 1], [0, 4, 3]], True),
        (TRI + [(-1.0, 0.0), (0.0, -1.0)], [[0, 1, 2], [0, 3, 4]], True),  # pinch
        (TRI + [(1.0, 1.0)], [[0, 1, 3], [1, 2, 3], [2, 0, 3]], True),  # fan
        (TRI + [(1.0, 1.0)], [[0, 1, 3], [1, 2, 3], [2, 0, 3], [0, 1, 2]], False),  # fan + cover
        (TRI + [(8.0, 0.0), (2.0, 2.0)], [[0, 1, 2], [1, 3, 4]], False),  # vertex 4 on edge 1-2... crossing
        (TRI + [(8.0, 0.0)], [[0, 1, 2], [0, 3, 2]], False),  # contains
        ([(0.0, 0.0), (1.0, 0.0), (2.0, 0.0)], [[0, 1, 2]], False),
    ],
)
def test_oracle_hand_cases(pts, tris, valid):
    assert oracle_validity(np.array(pts), np.array(tris))[0] == valid


def test_oracle_hull_and_unused():
    pts = np.array(TRI + [(4.0, 4.0), (1.0, 1.0)])
    assert oracle_covers_hull(pts, [[0, 1, 2], [1, 3, 2]])
    assert not oracle_covers_hull(pts, [[0, 1, 2]])
    assert oracle_unused(pts, [[0, 1, 2], [1, 3, 2]]) == [4]
    # collinear points on a hull edge count as covered
    pts = np.array([(0.0, 0.0), (1.0, 0.0), (2.0, 0.0), (0.0, 2.0)])
    assert oracle_covers_hull(pts, [[0, 1, 3], [1, 2, 3]])


# --------------------------------------------------------------------------
# comparison harness

STATS: Counter = Counter()


def examples(k: int) -> int:
    """max_examples, scaled by $DELCHECK_ORACLE_SCALE (e.g. 10 for a long run)."""
    return max(1, int(k * float(os.environ.get("DELCHECK_ORACLE_SCALE", "1"))))


def compare(points, triangles):
    """validate() must agree with the oracle; on valid inputs also hull and unused points."""
    points = np.asarray(points, dtype=np.float64).reshape(-1, 2)
    triangles = np.asarray(triangles, dtype=np.int64).reshape(-1, 3)
    # NaN / duplicates / bad indices are covered by tests/test_validity.py.
    assert np.isfinite(points).all()
    assume(len(triangles) > 0)
    assert ((triangles >= 0) & (triangles < len(points))).all()
    assume(len(np.unique(points, axis=0)) == len(points))
    expected, why = oracle_validity(points, triangles)
    got = validate(points, triangles)
    STATS["cases"] += 1
    STATS["valid" if expected else "invalid"] += 1
    event("oracle: valid" if expected else "oracle: invalid")
    assert got.valid == expected, (
        f"validate says valid={got.valid}, oracle says {expected} ({why});\n"
        f"findings={[(f.code, f.message) for f in got.findings]}\n"
        f"points={points.tolist()}\ntriangles={triangles.tolist()}"
    )
    if expected:
        hull = oracle_covers_hull(points, triangles)
        event(f"covers hull: {hull}")
        assert got.boundary_is_convex_hull == hull, (
            f"boundary_is_convex_hull={got.boundary_is_convex_hull}, oracle {hull}\n"
            f"points={points.tolist()}\ntriangles={triangles.tolist()}"
        )
        assert sorted(got.unused_points.tolist()) == oracle_unused(points, triangles)
    return expected


# --------------------------------------------------------------------------
# generators


def scipy_tris(points):
    """Qhull's Delaunay triangles, or None when Qhull refuses (all collinear, too few)."""
    if len(points) < 3:
        return None
    try:
        return Delaunay(points).simplices.astype(np.int64)
    except (QhullError, ValueError):
        return None


@st.composite
def random_cloud(draw, max_n=60):
    """Random points, sometimes snapped to a coarse dyadic grid (exact collinearities)."""
    n = draw(st.integers(3, max_n))
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    pts = rng.random((n, 2))
    bits = draw(st.sampled_from([None, None, 2, 3, 4, 6, 12, 30]))
    if bits is not None:
        pts = np.round(pts * 2**bits) / 2**bits
    if draw(st.booleans()):
        pts = pts * draw(st.sampled_from([1.0, 3.0, 1e-3, 1e6, 0.1])) - draw(st.sampled_from([0.0, 0.5, 1e4]))
    return np.unique(pts, axis=0)


@st.composite
def integer_grid(draw):
    """A random subset of an integer grid: many collinear and cocircular points."""
    nx, ny = draw(st.integers(2, 9)), draw(st.integers(2, 9))
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    keep = draw(st.sampled_from([1.0, 0.9, 0.7, 0.5, 0.3]))
    X, Y = np.meshgrid(np.arange(nx), np.arange(ny))
    pts = np.column_stack([X.ravel(), Y.ravel()]).astype(np.float64)
    pts = pts[rng.random(len(pts)) < keep]
    return pts


@st.composite
def small_integer_points(draw):
    """Few points on a tiny grid, drawn by hypothesis itself (shrinks well)."""
    coords = draw(st.lists(st.tuples(st.integers(0, 5), st.integers(0, 5)), min_size=3, max_size=14, unique=True))
    return np.array(coords, dtype=np.float64)


def delaunay_mesh(point_strategy):
    @st.composite
    def build(draw):
        pts = draw(point_strategy)
        tris = scipy_tris(pts)
        assume(tris is not None and len(tris) > 0)
        return pts, tris

    return build()


ANY_MESH = st.one_of(
    delaunay_mesh(random_cloud()), delaunay_mesh(integer_grid()), delaunay_mesh(small_integer_points())
)


@st.composite
def remove_some(draw, mesh):
    """Remove a random subset of triangles (holes, concavities, pinches, components)."""
    pts, tris = mesh
    mode = draw(st.sampled_from(["none", "few", "half", "most", "hypothesis"]))
    m = len(tris)
    if mode == "hypothesis" and m <= 40:
        keep = np.array(draw(st.lists(st.booleans(), min_size=m, max_size=m)))
    else:
        p = {"none": 1.0, "few": 0.9, "half": 0.5, "most": 0.15, "hypothesis": 0.6}[mode]
        rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
        keep = rng.random(m) < p
    if not keep.any():
        keep[draw(st.integers(0, m - 1))] = True
    return pts, tris[keep]


class Builder:
    """Points and triangles; points added at existing coordinates reuse that vertex."""

    def __init__(self, pts, tris):
        self.pts = [tuple(map(float, p)) for p in pts]
        self.index = {p: i for i, p in enumerate(self.pts)}
        self.tris = [list(map(int, t)) for t in tris]

    def vertex(self, p) -> int:
        p = (float(p[0]), float(p[1]))
        if p not in self.index:
            self.index[p] = len(self.pts)
            self.pts.append(p)
        return self.index[p]

    def arrays(self):
        return np.array(self.pts, dtype=np.float64), np.array(self.tris, dtype=np.int64).reshape(-1, 3)


def location(draw, b: Builder, rng):
    """A new location: uniform, on/near an edge, near a vertex, or a lattice-ish point."""
    pts = np.array(b.pts)
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    span = np.maximum(hi - lo, 1.0)
    kind = draw(st.sampled_from(["uniform", "midpoint", "on_edge", "near_vertex", "lattice"]))
    t = b.tris[rng.integers(len(b.tris))]
    u, v = pts[t[rng.integers(3)]], pts[t[rng.integers(3)]]
    if kind == "uniform":
        return lo - 0.25 * span + rng.random(2) * 1.5 * span
    if kind == "midpoint":
        return (u + v) / 2
    if kind == "on_edge":
        s = rng.random()
        return u + s * (v - u)
    if kind == "near_vertex":
        w = pts[rng.integers(len(pts))]
        return (
            np.nextafter(w, w + rng.choice([-1.0, 1.0], size=2))
            if rng.random() < 0.5
            else w + rng.normal(size=2) * 1e-3 * span
        )
    return np.round(lo + rng.random(2) * span * 2 - 0.5 * span)


@st.composite
def mutate(draw, mesh):
    """Apply 1-3 mutations that may or may not break validity; the oracle decides."""
    pts, tris = mesh
    b = Builder(pts, tris)
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    for _ in range(draw(st.integers(1, 3))):
        kind = draw(st.sampled_from(["move", "move", "shifted_copy", "extra", "reverse", "stack", "relabel"]))
        event(f"mutation {kind}")
        if kind == "move":
            v = int(rng.choice(np.unique(np.array(b.tris))))
            p = tuple(map(float, location(draw, b, rng)))
            if p in b.index:  # weld onto the vertex already there
                w = b.index[p]
                b.tris = [[w if x == v else x for x in t] for t in b.tris]
            else:
                del b.index[b.pts[v]]
                b.pts[v] = p
                b.index[p] = v
        elif kind == "shifted_copy":
            t = b.tris[rng.integers(len(b.tris))]
            P = np.array(b.pts)
            span = float(np.ptp(P, axis=0).max()) or 1.0
            shift = draw(st.sampled_from(["small", "edge", "lattice"]))
            if shift == "small":
                d = rng.normal(size=2) * 0.05 * span
            elif shift == "edge":
                d = P[t[1]] - P[t[0]]
            else:
                d = rng.integers(-2, 3, size=2).astype(float)
            b.tris.append([b.vertex(P[x] + d) for x in t])
        elif kind == "extra":
            ids = rng.choice(len(b.pts), size=3, replace=False)
            b.tris.append([int(x) for x in ids])
        elif kind == "reverse":
            flip = rng.random(len(b.tris)) < draw(st.sampled_from([0.1, 0.5, 1.0]))
            b.tris = [t[::-1] if f else t for t, f in zip(b.tris, flip)]
        elif kind == "relabel":
            # weld two vertices by index (no coordinates change)
            v, w = rng.choice(len(b.pts), size=2, replace=False)
            b.tris = [[int(w) if x == v else x for x in t] for t in b.tris]
        else:  # stack a second mesh, overlapping, touching along a side, or far away
            pts2, tris2 = draw(remove_some(draw(ANY_MESH)))
            P = np.array(b.pts)
            lo, hi = P.min(axis=0), P.max(axis=0)
            lo2, hi2 = pts2.min(axis=0), pts2.max(axis=0)
            where = draw(st.sampled_from(["same", "overlap", "right_of", "above", "far"]))
            if where == "same":
                d = np.zeros(2)
            elif where == "overlap":
                d = (lo + hi) / 2 - lo2
            elif where == "right_of":
                d = np.array([hi[0] - lo2[0], 0.0])
            elif where == "above":
                d = np.array([0.0, hi[1] - lo2[1]])
            else:
                d = np.array([2 * (hi[0] - lo[0]) + 10 * (hi2[0] - lo2[0]) + 1, 0.0])
            ids = [b.vertex(p + d) for p in pts2]
            b.tris += [[ids[x] for x in t] for t in tris2.tolist()]
    b.tris = [t for t in b.tris if len(set(t)) == 3] or b.tris[:1]
    return b.arrays()


@st.composite
def exact_symmetry(draw, mesh):
    """Relabel vertices, shuffle triangles and corners, mirror/swap axes, scale by 2**k.

    Every one is exact in floats, so the oracle's answer is unchanged; delcheck
    must not depend on them either.
    """
    pts, tris = mesh
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    pts, tris = pts.copy(), tris.copy()
    if draw(st.booleans()):
        perm = rng.permutation(len(pts))
        inv = np.empty_like(perm)
        inv[perm] = np.arange(len(perm))
        pts, tris = pts[perm], inv[tris]
    if draw(st.booleans()):
        tris = tris[rng.permutation(len(tris))]
        shift = rng.integers(3, size=len(tris))
        tris = np.array([np.roll(t, s) for t, s in zip(tris, shift)]).reshape(-1, 3)
    if draw(st.booleans()):
        pts[:, 0] = -pts[:, 0]
    if draw(st.booleans()):
        pts = pts[:, ::-1].copy()
    k = draw(st.sampled_from([0, 0, 0, 1, -3, 60, -60, 400, -400, 900, -900]))
    if k:
        scaled = np.ldexp(pts, k)
        back = np.ldexp(scaled, -k)
        # keep only scalings that are exact (no overflow, no subnormal rounding)
        if (
            np.isfinite(scaled).all()
            and (back == pts).all()
            and ((scaled == 0) | (np.abs(scaled) >= np.finfo(float).tiny)).all()
        ):
            pts = scaled
    return pts, tris


# --------------------------------------------------------------------------
# property tests


@settings(max_examples=examples(150))
@given(data=st.data())
def test_delaunay_of_random_points_with_triangles_removed(data):
    mesh = data.draw(remove_some(data.draw(delaunay_mesh(random_cloud()))))
    compare(*data.draw(exact_symmetry(mesh)))


@settings(max_examples=examples(150))
@given(data=st.data())
def test_delaunay_of_integer_grids_with_triangles_removed(data):
    pts_strategy = st.one_of(integer_grid(), small_integer_points())
    mesh = data.draw(remove_some(data.draw(delaunay_mesh(pts_strategy))))
    compare(*data.draw(exact_symmetry(mesh)))


@settings(max_examples=examples(300))
@given(data=st.data())
def test_mutated_meshes(data):
    mesh = data.draw(mutate(data.draw(remove_some(data.draw(ANY_MESH)))))
    if data.draw(st.booleans()):
        mesh = data.draw(remove_some(mesh))
    compare(*data.draw(exact_symmetry(mesh)))


@settings(max_examples=examples(100))
@given(data=st.data())
def test_reversed_triangles_keep_the_verdict(data):
    pts, tris = data.draw(remove_some(data.draw(ANY_MESH)))
    flip = np.array(data.draw(st.lists(st.booleans(), min_size=len(tris), max_size=len(tris))))
    flipped = tris.copy()
    flipped[flip] = flipped[flip][:, ::-1]
    assert compare(pts, flipped) == oracle_validity(pts, tris)[0]


@settings(max_examples=examples(150))
@given(data=st.data())
def test_stacked_meshes(data):
    a = data.draw(remove_some(data.draw(ANY_MESH)))
    b = Builder(*a)
    pts2, tris2 = data.draw(remove_some(data.draw(ANY_MESH)))
    # a shift by a lattice vector: grid meshes share (or T-junction) their vertices
    d = np.array(data.draw(st.tuples(st.integers(-9, 9), st.integers(-9, 9))), dtype=float)
    ids = [b.vertex(p + d) for p in pts2]
    b.tris += [[ids[x] for x in t] for t in tris2.tolist()]
    compare(*data.draw(exact_symmetry(b.arrays())))


def lattice_hull(coords):
    """Corners of the convex hull of integer points, counter-clockwise (monotone chain)."""
    pts = sorted(set(coords))

    def half(seq):
        chain = []
        for p in seq:
            while len(chain) >= 2 and orient(chain[-2], chain[-1], p) <= 0:
                chain.pop()
            chain.append(p)
        return chain

    return half(pts)[:-1] + half(pts[::-1])[:-1]


@st.composite
def polygons_sharing_corners(draw):
    """Two or three convex lattice polygons, each later one reusing corners of earlier ones.

    Each polygon is triangulated by a fan from a random corner or from an
    inner point. Polygons sharing two corners but no edge have boundary
    loops that may meet only at those vertices and cross there: they overlap
    although no two boundary edges cross or touch. Sometimes a strip of
    triangles around the outside joins them into one component.
    """
    b = Builder(np.zeros((0, 2)), [])
    corners_so_far: list[tuple[int, int]] = []
    for _ in range(draw(st.sampled_from([2, 2, 3]))):
        own = draw(st.lists(st.tuples(st.integers(-4, 4), st.integers(-4, 4)), min_size=1, max_size=5))
        if corners_so_far:
            shared = sorted(set(corners_so_far))
            own += draw(st.lists(st.sampled_from(shared), min_size=min(2, len(shared)), max_size=3))
        else:
            own += draw(st.lists(st.tuples(st.integers(-4, 4), st.integers(-4, 4)), min_size=2, max_size=2))
        hull = lattice_hull(own)
        if len(hull) < 3:
            continue
        corners_so_far += hull
        ids = [b.vertex(p) for p in hull]
        if draw(st.booleans()):
            s = draw(st.integers(0, len(ids) - 1))
            ids = ids[s:] + ids[:s]
            b.tris += [[ids[0], ids[k], ids[k + 1]] for k in range(1, len(ids) - 1)]
        else:
            cx = Fraction(sum(x for x, _ in hull), len(hull))
            cy = Fraction(sum(y for _, y in hull), len(hull))
            c = b.vertex((float(cx), float(cy)))
            b.tris += [[c, ids[k], ids[(k + 1) % len(ids)]] for k in range(len(ids))]
    assume(len(b.tris) > 0)
    return b.arrays()


@st.composite
def crossing_polygons(draw):
    """Convex polygons A and B with common corners c, d whose boundaries cross there.

    In a frame with c = (0, 0) and d = (L, 0): A is the hull of c, d and points
    above the axis with 0 <= x <= L, so c-d is an edge of A. B is the hull of
    c, d, points strictly inside A (convex combinations) and points below the
    axis with 0 < x < L, so c and d are corners of B, B's upper arc runs inside
    A and A's edge c-d runs inside B: they overlap, yet their boundary edges
    meet only at c and d. Each is fan-triangulated; a lattice shear varies the
    directions.
    """
    L = draw(st.integers(2, 6))
    tops = draw(st.lists(st.tuples(st.integers(0, L), st.integers(1, 4)), min_size=1, max_size=4))
    bottoms = draw(st.lists(st.tuples(st.integers(1, L - 1), st.integers(-4, -1)), min_size=1, max_size=4))
    c, d = (0, 0), (L, 0)
    A = lattice_hull([c, d] + tops)
    inner = []
    for t in draw(st.lists(st.sampled_from(tops), min_size=1, max_size=3)):
        w = draw(st.sampled_from([(1, 1, 1), (1, 1, 2), (2, 1, 1), (1, 2, 1), (3, 1, 4), (1, 3, 4)]))
        inner.append(
            (
                Fraction(w[0] * c[0] + w[1] * d[0] + w[2] * t[0], sum(w)),
                Fraction(w[0] * c[1] + w[1] * d[1] + w[2] * t[1], sum(w)),
            )
        )
    B = lattice_hull([c, d] + inner + bottoms)
    assert c in B and d in B
    k = draw(st.integers(-2, 2))
    b = Builder(np.zeros((0, 2)), [])
    for poly in (A, B):
        ids = [b.vertex((float(x + k * y), float(y))) for x, y in poly]
        if draw(st.booleans()):
            s = draw(st.integers(0, len(ids) - 1))
            ids = ids[s:] + ids[:s]
            b.tris += [[ids[0], ids[j], ids[j + 1]] for j in range(1, len(ids) - 1)]
        else:
            cx = sum((x for x, _ in poly), Fraction(0)) / len(poly)
            cy = sum((y for _, y in poly), Fraction(0)) / len(poly)
            m = b.vertex((float(cx + k * cy), float(cy)))
            b.tris += [[m, ids[j], ids[(j + 1) % len(ids)]] for j in range(len(ids))]
    return b.arrays()


@settings(max_examples=examples(200))
@given(data=st.data())
def test_polygons_crossing_at_shared_corners(data):
    mesh = data.draw(crossing_polygons())
    assert not oracle_validity(*mesh)[0]
    compare(*data.draw(exact_symmetry(mesh)))


@settings(max_examples=examples(400))
@given(data=st.data())
def test_convex_polygons_sharing_corners(data):
    mesh = data.draw(polygons_sharing_corners())
    if data.draw(st.booleans()):
        mesh = data.draw(remove_some(mesh))
    compare(*data.draw(exact_symmetry(mesh)))


# --------------------------------------------------------------------------
# regression cases found by the comparison (they assert the oracle's answer)


def test_loops_crossing_at_two_shared_vertices_overlap():
    """A triangle and a kite share vertices 0 and 1 but no edge; the boundary
    loops meet only at those vertices, where they cross. Triangle (0, 1, 4) is
    covered twice. The verdict must not depend on where each loop starts."""
    pts = np.array([[0.0, 0.0], [2.0, 0.0], [1.0, 1.0], [1.0, -1.0], [1.0, 0.5]])
    assert not oracle_validity(pts, [[2, 0, 1], [3, 1, 4], [3, 4, 0]])[0]
    for tris in ([[0, 1, 2], [3, 1, 4], [3, 4, 0]], [[2, 0, 1], [3, 1, 4], [3, 4, 0]]):
        assert not validate(pts, np.array(tris)).valid, tris


def test_single_boundary_loop_crossing_itself_at_a_vertex_overlaps():
    """The same triangle and kite joined by a strip around vertex 1 into one
    component: its one boundary loop passes vertex 0 twice and crosses itself
    there (and at vertex 1 it enters the overlap). Left of some of its edges
    the winding number is 1, left of others 2; triangles (0, 1, 2) and
    (3, 4, 0) overlap."""
    pts = np.array([[0.0, 0.0], [2.0, 0.0], [1.0, 1.0], [1.0, -1.0], [1.0, 0.5], [3.0, 1.0], [3.0, -1.0]])
    tris = np.array([[1, 6, 5], [0, 1, 2], [3, 1, 4], [3, 4, 0], [1, 5, 2], [1, 3, 6]])
    assert not oracle_validity(pts, tris)[0]
    assert not validate(pts, tris).valid
