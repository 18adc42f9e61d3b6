"""Property tests of verify and repair on the point sets the other suites do not draw.

test_verify_oracle.py and test_repair.py already draw random float sets,
small integer grids, radius-5 lattice rings and cos/sin rings, with Triangle
or a sweep and random flips. This module adds, for both verify and repair:

* point sets with **duplicates** (a vertex split into copies that different
  triangles use: a seam), with and without ``merge_duplicates``;
* **collinear runs**: several exact lines of dyadic points, through each
  other and along the hull, plus a few free points;
* **exactly cocircular rings**: concentric and offset Pythagorean circles of
  radius 5, 25 and 65 (20 to 36 cocircular points each), with the centre;
* **integer grids far from the origin** (offsets up to 2**40, where every
  coordinate difference cancels most bits);
* every family at **tiny and huge scales** (2**-1000 to 2**1000, exact, and
  1e-300, 1e300, 0.1, 1/3, not exact), and with ``-0.0`` coordinates;
* triangulations: Triangle's Delaunay triangulation and random **legal
  flips** of it, the x-sorted sweep, **non-convex domains** (triangles
  removed: concavities, holes, pinched vertices), **unused points**, the
  L-shaped and holed PSLG domains of meshgen with random interior
  constraints, **terrain** files (3D height fields), and files repaired
  from one format into another.

Properties: verify agrees with the exact oracle (tests/oracle.py) in both
modes; repair's output is exactly Delaunay (constrained Delaunay in
constrained mode, with every constraint and boundary edge kept), uses the
input's points bit for bit (the input array is not touched), is
deterministic (two runs give identical arrays) and idempotent (repairing
the output changes nothing).
"""

from __future__ import annotations

import meshgen as mg
import numpy as np
import oracle as o
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from delcheck import repair, repair_file, verify
from delcheck.errors import InvalidMeshError
from delcheck.io import read_mesh

# ---------------------------------------------------------------------------
# point-set strategies

_LATTICE = {
    r: [(x, y) for x in range(-r, r + 1) for y in range(-r, r + 1) if x * x + y * y == r * r] for r in (5, 25, 65)
}
EXACT_SCALES = [1.0, 2.0**-1000, 2.0**-500, 2.0**-40, 2.0**40, 2.0**500, 2.0**1000]
INEXACT_SCALES = [0.1, 1 / 3, 1e5, 1e-300, 1e300]


@st.composite
def collinear_runs(draw):
    """2 to 4 exact lines p + t u (dyadic p, u, integer t), crossing, plus a few free lattice points."""
    pts = []
    for _ in range(draw(st.integers(2, 4))):
        p = (draw(st.integers(-8, 8)), draw(st.integers(-8, 8)))
        u = draw(st.sampled_from([(1, 0), (0, 1), (1, 1), (1, -1), (2, 1), (1, 3), (-3, 2)]))
        ts = draw(st.lists(st.integers(-6, 6), min_size=2, max_size=8, unique=True))
        pts += [(p[0] + t * u[0], p[1] + t * u[1]) for t in ts]
    pts += draw(st.lists(st.tuples(st.integers(-10, 10), st.integers(-10, 10)), max_size=5))
    return [(x / 4.0, y / 4.0) for x, y in pts]


@st.composite
def cocircular_rings(draw):
    """Exact Pythagorean rings (some concentric, some offset), the centre, a few extra lattice points."""
    pts = []
    for _ in range(draw(st.integers(1, 3))):
        r = draw(st.sampled_from(sorted(_LATTICE)))
        ring = _LATTICE[r]
        keep = draw(st.lists(st.sampled_from(ring), min_size=3, max_size=min(len(ring), 24), unique=True))
        cx, cy = draw(st.sampled_from([(0, 0), (0, 0), (7, -3), (40, 0)]))
        pts += [(x + cx, y + cy) for x, y in keep]
    if draw(st.booleans()):
        pts.append((0, 0))
    pts += draw(st.lists(st.tuples(st.integers(-70, 70), st.integers(-70, 70)), max_size=4))
    return [(float(x), float(y)) for x, y in pts]


@st.composite
def far_grids(draw):
    """Integer grid points (a random subset) translated by up to 2**40."""
    cells = draw(st.lists(st.tuples(st.integers(0, 6), st.integers(0, 6)), min_size=3, max_size=40, unique=True))
    off = draw(st.sampled_from([0, 2**20, 2**40, -(2**33)]))
    return [(float(x + off), float(y - off)) for x, y in cells]


_unit = st.floats(0, 1, allow_nan=False).filter(lambda v: v == 0 or v > 1e-30)
float_sets = st.lists(st.tuples(_unit, _unit), min_size=3, max_size=30, unique=True)

point_sets = st.one_of(collinear_runs(), cocircular_rings(), far_grids(), float_sets)


def _usable(pts) -> np.ndarray | None:
    """Distinct points, at least three, not all collinear (exact)."""
    arr = np.array(sorted(set(map(tuple, np.asarray(pts, dtype=np.float64).tolist()))), dtype=np.float64)
    if len(arr) < 3 or not np.all(np.isfinite(arr)):
        return None
    if all(o.orient(arr[0], arr[1], r) == 0 for r in arr[2:]):
        return None
    return arr


def _negative_zeros(pts: np.ndarray, mask) -> np.ndarray:
    """Turn the chosen zero coordinates into -0.0 (the same number, other bits)."""
    out = pts.copy()
    flip = (out == 0) & mask
    out[flip] = -0.0
    return out


@st.composite
def meshes(draw, *, allow_unused=True, allow_removal=True):
    """(points, triangles, how) for a random family, scale, triangulation, flips and removals."""
    raw = draw(point_sets)
    scale = draw(st.sampled_from(EXACT_SCALES + INEXACT_SCALES))
    exact_scale = scale in EXACT_SCALES
    base = _usable(raw)
    assume(base is not None)
    with np.errstate(over="ignore", under="ignore"):
        pts = base * scale
    assume(np.all(np.isfinite(pts)))
    pts = _usable(pts)  # inexact scales may merge points
    assume(pts is not None and len(pts) == len(base))
    how = draw(st.sampled_from(["triangle", "sweep"]))
    if how == "triangle" and exact_scale:  # Delaunay before an exact scaling is Delaunay after it
        verts, tris = mg.triangle_delaunay(pts / scale)
        assume(len(verts) == len(pts))
        pts = verts * scale
    else:
        how = "sweep"
        tris = mg.sweep_triangulation(pts)
    flips = draw(st.integers(0, 12))
    tris = mg.perturbed(pts, tris, flips, draw(st.integers(0, 2**16)))
    if allow_removal and len(tris) > 3 and draw(st.booleans()):
        k = draw(st.integers(1, max(1, len(tris) // 4)))
        drop = draw(st.lists(st.integers(0, len(tris) - 1), min_size=k, max_size=k, unique=True))
        kept = np.delete(tris, drop, axis=0)
        assume(len(kept) and not o.mesh_problems(pts, kept))  # still one fan per vertex
        tris = kept
        how += "-removed"
    if allow_unused and draw(st.integers(0, 4)) == 0:
        extra = draw(st.lists(st.tuples(_unit, _unit), min_size=1, max_size=4))
        lo, hi = pts.min(axis=0), pts.max(axis=0)
        more = lo + np.array(extra) * (hi - lo)
        cand = np.vstack([pts, more])
        assume(np.all(np.isfinite(cand)) and len({tuple(p) for p in cand.tolist()}) == len(cand))
        pts = cand
        how += "-unused"
    if draw(st.integers(0, 3)) == 0:
        pts = _negative_zeros(
            pts, np.array(draw(st.lists(st.booleans(), min_size=pts.size, max_size=pts.size))).reshape(pts.shape)
        )
    return pts, tris, how


# ---------------------------------------------------------------------------
# helpers


def bits(a) -> np.ndarray:
    return np.ascontiguousarray(a, dtype=np.float64).view(np.uint64)


def edges(tris) -> set[tuple[int, int]]:
    out = set()
    for a, b, c in np.asarray(tris).tolist():
        for u, v in ((a, b), (b, c), (c, a)):
            out.add((min(u, v), max(u, v)))
    return out


def expected_report(pts, tris, mode="delaunay", lines=None):
    fixed = None if mode == "delaunay" or lines is None else [tuple(x) for x in np.asarray(lines).tolist()]
    nd = o.non_delaunay_edges(pts, tris, fixed=fixed)
    unused = o.unused_points(pts, tris)
    # The README's boundary_is_convex_hull is geometric: the triangles cover exactly conv(S) (an unused
    # point on a hull edge is reported as unused, not as a boundary problem).
    hull = o.area2(pts, mg.ccw(pts, tris)) == o.hull_area2(pts)
    if not unused:
        assert hull == o.is_convex_hull_boundary(pts, tris)
    return {
        "non_delaunay_edges": nd,
        "cocircular_edges": o.cocircular_edges(pts, tris, fixed=fixed),
        "unused_points": unused,
        "boundary_is_convex_hull": hull,
        "delaunay": not nd and not unused and (hull or mode == "constrained"),
    }


def got_report(report):
    return {
        "non_delaunay_edges": [(tuple(d["edge"]), tuple(d["opposite"])) for d in report.non_delaunay_edges],
        "cocircular_edges": report.cocircular_edges,
        "unused_points": list(report.unused_points),
        "boundary_is_convex_hull": report.boundary_is_convex_hull,
        "delaunay": report.delaunay,
    }


def assert_verify_agrees(pts, tris, mode="delaunay", lines=None):
    report = verify(pts, tris, lines, mode=mode)
    assert report.valid, [(f.code, f.message) for f in report.findings]
    exp = expected_report(pts, tris, mode, lines)
    assert got_report(report) == exp
    assert report.exit_code == (0 if exp["delaunay"] else 1)
    return exp


def assert_same_result(r1, r2):
    for name in ("triangles", "lines", "source_triangles", "unused_points", "vertex_map"):
        a, b = getattr(r1, name), getattr(r2, name)
        assert (a is None and b is None) or (a.dtype == b.dtype and np.array_equal(a, b)), name
    assert (r1.flips, r1.inserted_points, r1.triangles_added, r1.edges_changed, r1.rebuilt) == (
        r2.flips,
        r2.inserted_points,
        r2.triangles_added,
        r2.edges_changed,
        r2.rebuilt,
    )


def checked_repair(pts, tris, lines=None, **kw):
    """repair twice (deterministic), on a copy watched for changes; the points come back bit for bit."""
    before = pts.copy()
    r1 = repair(pts, tris, lines, **kw)
    assert np.array_equal(bits(pts), bits(before)), "repair modified its input"
    assert np.array_equal(bits(r1.points), bits(before)), "the result's points differ from the input's"
    r2 = repair(pts.copy(), None if tris is None else np.array(tris), None if lines is None else np.array(lines), **kw)
    assert_same_result(r1, r2)
    return r1


def assert_exact_delaunay(pts, tris, representatives=None):
    """The oracle's full verdict: valid, CCW, every point used, hull boundary, locally and globally Delaunay."""
    if representatives is not None:  # only the welded points count
        index = -np.ones(len(pts), dtype=np.int64)
        index[representatives] = np.arange(len(representatives))
        pts, tris = pts[representatives], index[tris]
        assert (tris >= 0).all()
    assert o.mesh_problems(pts, tris) == []
    assert o.is_delaunay(pts, tris)
    if len(pts) <= 60:
        assert o.is_delaunay_global(pts, tris)
    assert o.area2(pts, tris) == o.hull_area2(pts)


# ---------------------------------------------------------------------------
# verify


@given(meshes())
def test_verify_agrees_with_the_oracle(case):
    pts, tris, how = case
    assert_verify_agrees(pts, tris)


@given(meshes(allow_unused=False), st.data())
def test_verify_constrained_agrees_with_the_oracle(case, data):
    pts, tris, how = case
    candidates = sorted(edges(tris))
    lines = np.array(data.draw(st.lists(st.sampled_from(candidates), max_size=8, unique=True)), dtype=np.int64).reshape(
        -1, 2
    )
    assert_verify_agrees(pts, tris, "constrained", lines)


# ---------------------------------------------------------------------------
# repair, default mode


@given(meshes())
def test_repair_is_exactly_delaunay_deterministic_and_idempotent(case):
    pts, tris, how = case
    r = checked_repair(pts, tris)
    assert_exact_delaunay(pts, r.triangles)
    assert r.unused_points.size == 0
    again = repair(pts, r.triangles)
    assert again.flips == 0 and again.inserted_points == 0 and again.edges_changed == 0
    assert np.array_equal(again.triangles, r.triangles)
    assert verify(pts, r.triangles).delaunay
    if "removed" not in how and "unused" not in how:
        assert not r.rebuilt


@given(point_sets, st.sampled_from(EXACT_SCALES + INEXACT_SCALES))
def test_repair_from_bare_points(raw, scale):
    pts = _usable(raw)
    assume(pts is not None)
    with np.errstate(over="ignore", under="ignore"):
        scaled = pts * scale
    pts = _usable(scaled) if np.all(np.isfinite(scaled)) else None
    assume(pts is not None)
    r = checked_repair(pts, None)
    assert r.rebuilt
    assert_exact_delaunay(pts, r.triangles)


# ---------------------------------------------------------------------------
# duplicates


@st.composite
def seams(draw):
    """A mesh whose chosen vertices are split into copies (appended), used by alternate triangles."""
    pts, tris, how = draw(meshes(allow_unused=False, allow_removal=False))
    n = len(pts)
    split = draw(st.lists(st.integers(0, n - 1), min_size=1, max_size=min(4, n), unique=True))
    copies = draw(st.lists(st.integers(1, 2), min_size=len(split), max_size=len(split)))
    P = [pts]
    T = tris.copy()
    nxt = n
    for v, k in zip(split, copies):
        rows = np.flatnonzero((tris == v).any(axis=1))
        for c in range(k):
            P.append(pts[v][None, :])
            use = rows[c + 1 :: k + 1]
            T[use] = np.where(T[use] == v, nxt, T[use])
            nxt += 1
    return np.vstack(P), T, tris, pts, how


@given(seams())
def test_duplicates_verify_and_repair(case):
    P, T, tris, pts, how = case
    n = len(pts)
    groups = {}
    for i, p in enumerate(P.tolist()):
        groups.setdefault((p[0] + 0.0, p[1] + 0.0), []).append(i)
    used = set(T.reshape(-1).tolist())
    pinched = sorted(i for g in groups.values() if len([v for v in g if v in used]) > 1 for i in g if i in used)
    report = verify(P, T)
    finding = next(f for f in report.findings if f.code == "duplicate_points")
    if pinched:
        # two used copies of a point are an error without merging: exit 3, naming the used copies
        assert not report.valid and report.exit_code == 3 and finding.severity == "error"
        assert sorted(finding.vertices) == pinched
        with pytest.raises(InvalidMeshError, match="--merge-duplicates"):
            repair(P, T)
    else:
        # a copy no triangle uses is covered by the used one (issue 11): info, the oracle's verdict
        pairs = sorted([c, next(v for v in g if v in used)] for g in groups.values() for c in g if c not in used)
        assert finding.severity == "info" and report.duplicate_points == pairs
        assert got_report(report) == expected_report(pts, tris)
    # welded: the same verdicts as the oracle on the original mesh
    merged = verify(P, T, merge_duplicates=True)
    exp = expected_report(pts, tris)
    assert merged.valid
    assert got_report(merged)["non_delaunay_edges"] == exp["non_delaunay_edges"]
    assert merged.cocircular_edges == exp["cocircular_edges"] and merged.delaunay == exp["delaunay"]
    assert "merged_duplicates" in [f.code for f in merged.findings]
    # repair welds every copy to the lowest id with its coordinates, and uses only those
    r = checked_repair(P, T, merge_duplicates=True)
    expected_map = np.arange(len(P))
    for g in groups.values():
        expected_map[g] = min(g)
    assert np.array_equal(r.vertex_map, expected_map)
    assert np.isin(r.triangles, np.arange(n)).all()
    assert_exact_delaunay(P, r.triangles, representatives=np.arange(n))


# ---------------------------------------------------------------------------
# constrained mode


@st.composite
def constrained_cases(draw):
    """A PSLG domain (L-shape, square with a hole, square with segments) or a random non-convex mesh,
    randomly flipped away from its constraints, and a random set of extra interior constraints."""
    kind = draw(st.sampled_from(["l_shape", "hole", "segments", "random"]))
    if kind == "l_shape":
        pts, tris, segs = mg.l_shape("pq25a0.05Q")
    elif kind == "hole":
        pts, tris, segs = mg.square_with_hole("pq25a0.05Q")
    elif kind == "segments":
        pts, tris, segs = mg.square_with_segments(draw(st.integers(0, 2**16)), n=draw(st.integers(0, 25)))
    else:
        pts, tris, _ = draw(meshes(allow_unused=False))
        segs = np.zeros((0, 2), dtype=np.int64)
    interior = sorted(set(o.interior_edges(tris)) - {tuple(sorted(s)) for s in segs.tolist()})
    extra = draw(st.lists(st.sampled_from(interior), max_size=6, unique=True)) if interior else []
    lines = np.array(sorted({tuple(sorted(s)) for s in segs.tolist()} | set(extra)), dtype=np.int64).reshape(-1, 2)
    fixed = [tuple(x) for x in lines.tolist()]
    tris = mg.perturbed(pts, tris, draw(st.integers(0, 30)), draw(st.integers(0, 2**16)), fixed=fixed)
    scale = draw(st.sampled_from([1.0, 2.0**-600, 2.0**600, 2.0**-1000]))
    with np.errstate(over="ignore", under="ignore"):
        pts = pts * scale
    # 2**-1000 takes Triangle's Steiner points into the subnormal range, where some lose bits
    assume(np.all(np.isfinite(pts)))
    assume(len({tuple(p) for p in pts.tolist()}) == len(pts) and not o.mesh_problems(pts, tris))
    return pts, tris, lines, kind


@settings(max_examples=max(10, settings.default.max_examples * 3 // 4))  # slower examples: 30 in CI
@given(constrained_cases())
def test_constrained_repair_keeps_constraints_and_is_cdt(case):
    pts, tris, lines, kind = case
    assert_verify_agrees(pts, tris, "constrained", lines)
    r = checked_repair(pts, tris, lines, mode="constrained")
    out = edges(r.triangles)
    kept = {tuple(x) for x in np.sort(lines, axis=1).tolist()}
    result_lines = {tuple(x) for x in np.sort(r.lines, axis=1).tolist()}
    assert result_lines <= out  # every constraint is an edge of the result
    if r.inserted_points == 0:  # nothing split them: the constraints and the boundary are the input's
        assert result_lines == kept
        assert set(o.boundary_edges(r.triangles)) == set(o.boundary_edges(tris))
    assert o.area2(pts, r.triangles) == o.area2(pts, tris)  # the domain is kept
    assert o.mesh_problems(pts, r.triangles) == []
    fixed = sorted(result_lines | set(o.boundary_edges(r.triangles)))
    assert o.non_delaunay_edges(pts, r.triangles, fixed=fixed) == []
    check = verify(pts, r.triangles, r.lines, mode="constrained")
    assert check.valid and not check.non_delaunay_edges and not check.missing_constraints
    assert check.unused_points == r.unused_points.tolist()  # only points outside the domain
    again = repair(pts, r.triangles, r.lines, mode="constrained")
    assert again.flips == 0 and np.array_equal(again.triangles, r.triangles)


# ---------------------------------------------------------------------------
# terrain files: repair keeps z bit for bit


@settings(max_examples=max(5, settings.default.max_examples // 4))  # files: 10 in CI
@given(
    st.integers(8, 60),
    st.integers(0, 2**16),
    st.integers(1, 25),
    st.sampled_from(["ply", "obj", "off"]),
    st.sampled_from([1.0, 2.0**-300, 2.0**300]),
)
def test_terrain_file_repair_keeps_every_coordinate(tmp_path_factory, n, seed, flips, fmt, scale):
    pts, tris = mg.terrain(n, seed)
    pts = pts * scale
    bad = mg.perturbed(pts[:, :2], tris, flips, seed)
    d = tmp_path_factory.mktemp("terrain")
    src = mg.write(d / f"in.{fmt}", pts, bad, fmt if fmt != "ply" else "ply_binary")
    out = d / f"out.{fmt}"
    summary = repair_file(src, out)
    assert summary.delaunay
    back = read_mesh(out)
    assert np.array_equal(bits(back.points), bits(read_mesh(src).points))  # x, y and z, in order
    assert_exact_delaunay(back.points[:, :2], back.triangles)
    again = repair_file(out, d / f"again.{fmt}")
    assert again.result.flips == 0
    assert np.array_equal(read_mesh(d / f"again.{fmt}").triangles, back.triangles)


# ---------------------------------------------------------------------------
# repair_file across formats: the written file reads back, bit for bit, and is Delaunay

# Gmsh in both directions (4.1 binary and 2.2 ASCII in, 4.1 or the input's 2.2 out): fixed
# finding "repair-gmsh-output" (tests/fixtures/fuzz/README.md).
_IN_FORMATS = ["obj", "off", "ply_ascii", "ply_binary", "vtk", "msh", "msh22"]
_OUT_EXTENSIONS = [".obj", ".off", ".ply", ".vtk", ".vtu", ".msh"]


@settings(max_examples=max(5, settings.default.max_examples // 2))  # files: 20 in CI
@given(meshes(), st.sampled_from(_IN_FORMATS), st.sampled_from(_OUT_EXTENSIONS))
def test_repair_file_round_trip_across_formats(tmp_path_factory, case, fmt, out_ext):
    from delcheck.io import write_mesh

    pts, tris, how = case
    d = tmp_path_factory.mktemp("formats")
    if fmt == "vtk":
        src = d / "in.vtk"
        write_mesh(src, pts, tris)
    elif fmt in ("msh", "msh22"):
        src = d / "in.msh"
        write_mesh(src, pts, tris, file_format="gmsh" if fmt == "msh" else "gmsh22", binary=fmt == "msh")
    else:
        src = mg.write(d / f"in.{'ply' if fmt.startswith('ply') else fmt}", pts, tris, fmt)
    before = read_mesh(src)
    out = d / f"out{out_ext}"
    summary = repair_file(src, out)
    assert summary.delaunay
    back = read_mesh(out)
    assert np.array_equal(bits(back.points[:, :2]), bits(before.points[:, :2]))  # every vertex, in order
    if back.points.shape[1] == 3 and before.points.shape[1] == 3:
        assert np.array_equal(bits(back.points[:, 2]), bits(before.points[:, 2]))
    assert_exact_delaunay(before.points[:, :2], back.triangles)
    assert verify(back.points[:, :2], back.triangles).delaunay
