"""Tests of delcheck.repair (src/delcheck/_repair) against independent references.

References: scipy.spatial.Delaunay (Qhull) and Shewchuk's Triangle for the
Delaunay / constrained Delaunay triangulation in general position (compared as
sets of sorted triangles), and the brute-force exact oracle (tests/oracle.py,
Fraction arithmetic, no delcheck code) on every output.

Run as a script for the benchmark (not a test)::

    python tests/test_repair.py 1e5 1e6
"""

from __future__ import annotations

import os
import sys
import time
from contextlib import contextmanager, nullcontext

import engines
import meshgen
import numpy as np
import oracle
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from repair_reference import lawson as _lawson
from repair_reference import lawson_reference as _lawson_reference

from delcheck import RepairResult, repair
from delcheck import check as check_module
from delcheck._repair import cpu, driver, inplace, selfcheck
from delcheck._repair import far as far_path
from delcheck._repair.kernels import kernels
from delcheck.errors import InternalError, InvalidMeshError, UsageError

# --------------------------------------------------------------------------
# helpers


def tri_set(triangles) -> set[tuple[int, ...]]:
    return {tuple(sorted(int(v) for v in t)) for t in np.asarray(triangles)}


def edge_set(triangles) -> set[tuple[int, int]]:
    out = set()
    for a, b, c in np.asarray(triangles).tolist():
        for u, v in ((a, b), (b, c), (c, a)):
            out.add((min(u, v), max(u, v)))
    return out


def assert_delaunay(points, result: RepairResult):
    """The oracle's full verdict plus structural checks on a default-mode result."""
    tris = result.triangles
    assert tris.dtype == np.int64 and tris.ndim == 2 and tris.shape[1] == 3
    assert oracle.mesh_problems(points, tris) == []  # valid, strictly CCW as given
    assert oracle.is_delaunay(points, tris)
    if len(points) <= 150:
        assert oracle.is_delaunay_global(points, tris)
    assert oracle.area2(points, tris) == oracle.hull_area2(points)


def assert_stats(points, triangles_in, result: RepairResult):
    """Every statistic recomputed by brute force."""
    tin = np.asarray(triangles_in)
    by_set = {}
    for i, t in enumerate(tin.tolist()):
        by_set.setdefault(tuple(sorted(t)), i)
    expected_src = [by_set.get(tuple(sorted(t)), -1) for t in result.triangles.tolist()]
    assert result.source_triangles.tolist() == expected_src
    assert result.edges_changed == len(edge_set(result.triangles) - edge_set(tin)) if len(tin) else True
    used_in = {int(v) for v in tin.reshape(-1)}
    used_out = {int(v) for v in result.triangles.reshape(-1)}
    assert result.inserted_points == len(used_out - used_in)
    if not result.rebuilt:
        assert result.triangles_added == len(result.triangles) - len(tin)


def flipped(points, triangles, n, seed, fixed=()):
    return meshgen.perturbed(points, triangles, n, seed, fixed=fixed)


def patch_kernel(monkeypatch, name, fn):
    """Replace repair's kernel ``name`` whichever module serves it (delcheck._core or the Python one)."""
    from delcheck import _repair_kernels, engine

    monkeypatch.setattr(_repair_kernels, name, fn)
    core = engine.core()
    if core is not None and hasattr(core, name):
        monkeypatch.setattr(core, name, fn)


def kernel_modules():
    """The modules holding repair's kernels: delcheck._core (when built) and the Python kernels."""
    from delcheck import _repair_kernels

    try:
        from delcheck import _core
    except ImportError:
        return [_repair_kernels]
    return [_core, _repair_kernels]


# --------------------------------------------------------------------------
# small exact cases


def test_kite_is_flipped(kite):
    pts, tris = kite
    r = repair(pts, tris)
    assert r.flips == 1 and r.edges_changed == 1
    assert tri_set(r.triangles) == {(0, 1, 3), (1, 2, 3)}
    assert r.source_triangles.tolist() == [-1, -1]
    assert r.check.delaunay and not r.rebuilt


def test_cocircular_square_unchanged(square):
    pts, tris = square
    r = repair(pts, tris)
    assert r.flips == 0 and np.array_equal(r.triangles, tris)
    assert r.source_triangles.tolist() == [0, 1]


def test_points_untouched_and_same_array():
    pts, tris = meshgen.random_delaunay(60, 1)
    bad = flipped(pts, tris, 15, 2)
    pts_copy, bad_copy = pts.copy(), bad.copy()
    r = repair(pts, bad)
    assert r.points is pts
    assert np.array_equal(pts, pts_copy) and np.array_equal(bad, bad_copy)


def test_clockwise_input_reoriented():
    pts, tris = meshgen.random_delaunay(40, 3)
    cw = tris[:, [0, 2, 1]]
    r = repair(pts, cw)
    assert r.flips == 0 and tri_set(r.triangles) == tri_set(tris)
    assert r.source_triangles.tolist() == list(range(len(tris)))
    assert oracle.mesh_problems(pts, r.triangles) == []
    assert any(f.code == "reoriented_triangles" for f in r.findings)


# --------------------------------------------------------------------------
# default mode: equality with the references in general position


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_random_flips_give_scipy_and_triangle_dt(seed):
    pts, tris = meshgen.random_delaunay(250, seed)
    bad = flipped(pts, tris, 120, seed + 10)
    r = repair(pts, bad)
    assert tri_set(r.triangles) == tri_set(tris)
    _, ttri = meshgen.triangle_delaunay(pts)
    assert tri_set(r.triangles) == tri_set(ttri)
    assert_delaunay(pts, r)
    assert_stats(pts, bad, r)
    assert r.flips >= r.edges_changed > 0


def test_sweep_triangulation_input():
    pts = meshgen.random_points(400, 5)
    sweep = meshgen.sweep_triangulation(pts)
    r = repair(pts, sweep)
    assert tri_set(r.triangles) == tri_set(meshgen.scipy_delaunay(pts))
    assert_delaunay(pts, r)
    assert_stats(pts, sweep, r)


def test_bare_point_set_and_rebuild():
    pts = meshgen.random_points(300, 7)
    dt = meshgen.scipy_delaunay(pts)
    r = repair(pts)
    assert r.rebuilt and r.rebuild_reason
    assert tri_set(r.triangles) == tri_set(dt)
    assert r.inserted_points == len(pts) and r.triangles_added == len(dt)
    assert_delaunay(pts, r)
    r2 = repair(pts, np.zeros((0, 3), dtype=np.int64))
    assert np.array_equal(r.triangles, r2.triangles)
    # rebuild ignores (here valid) connectivity; unchanged triangles are still mapped
    bad = flipped(pts, dt, 40, 1)
    r3 = repair(pts, bad, rebuild=True)
    assert r3.rebuilt and tri_set(r3.triangles) == tri_set(dt)
    assert_stats(pts, bad, r3)


def test_kernel_matches_reference_path():
    for seed in range(4):
        pts, tris = meshgen.random_delaunay(120, seed)
        bad = flipped(pts, tris, 60, seed)
        a, fa = _lawson(pts, bad)
        b, fb = _lawson_reference(pts, bad)
        assert np.array_equal(a, b) and fa == fb
        assert tri_set(a) == tri_set(tris)
    # a near-degenerate case: integer grid with its sweep triangulation
    pts, _ = meshgen.grid(7, 6, seed=0)
    sweep = meshgen.sweep_triangulation(pts)
    a, fa = _lawson(pts, sweep)
    b, fb = _lawson_reference(pts, sweep)
    assert np.array_equal(a, b) and fa == fb
    assert oracle.non_delaunay_edges(pts, a) == []


def test_kernel_matches_reference_with_fixed_edges():
    pts, tris, segs = meshgen.square_with_segments(3, 60)
    bad = flipped(pts, tris, 40, 1, fixed=segs)
    from delcheck.mesh import pair_halfedges

    flat = bad.reshape(-1)
    end = bad[:, [1, 2, 0]].reshape(-1)
    keys = {(min(a, b), max(a, b)) for a, b in segs.tolist()}
    fixed = np.array([(min(a, b), max(a, b)) in keys for a, b in zip(flat.tolist(), end.tolist())])
    H = pair_halfedges(bad, len(pts)).halfedges
    a, fa = _lawson(pts, bad, H, fixed)
    b, fb = _lawson_reference(pts, bad, H, fixed)
    assert np.array_equal(a, b) and fa == fb
    assert tri_set(a) == tri_set(tris)


def test_determinism():
    pts, tris = meshgen.random_delaunay(200, 11)
    bad = flipped(pts, tris, 80, 3)
    sub = bad[: len(bad) * 2 // 3]
    r1, r2 = repair(pts, sub), repair(pts, sub)
    assert np.array_equal(r1.triangles, r2.triangles) and r1.flips == r2.flips
    assert np.array_equal(r1.source_triangles, r2.source_triangles)


def test_idempotent():
    pts, tris = meshgen.random_delaunay(150, 4)
    r = repair(pts, flipped(pts, tris, 50, 4))
    again = repair(pts, r.triangles)
    assert again.flips == 0 and again.inserted_points == 0 and again.edges_changed == 0
    assert np.array_equal(again.triangles, r.triangles)
    assert again.source_triangles.tolist() == list(range(len(r.triangles)))


# --------------------------------------------------------------------------
# default mode: covering the hull, inserting points


def test_non_convex_domain_filled():
    pts, tris, _ = meshgen.l_shape()
    r = repair(pts, tris)
    assert r.triangles_added > 0 and not r.rebuilt
    assert_delaunay(pts, r)
    assert_stats(pts, tris, r)
    # the input triangles are kept where they are already Delaunay
    assert np.count_nonzero(r.unchanged) >= len(tris) - 2 * r.flips


def test_hole_filled():
    pts, tris, _ = meshgen.square_with_hole()
    r = repair(pts, tris)
    assert r.triangles_added > 0 and not r.rebuilt
    assert_delaunay(pts, r)
    assert_stats(pts, tris, r)


def test_triangular_hole_and_vertex_star_removed():
    pts, tris = meshgen.random_delaunay(120, 8)
    # one interior triangle removed: a 3-edge hole closed by a single ear
    from delcheck.mesh import pair_halfedges

    H = pair_halfedges(tris, len(pts)).halfedges.reshape(-1, 3)
    interior = np.flatnonzero((H >= 0).all(axis=1))
    t = int(interior[len(interior) // 2])
    r = repair(pts, np.delete(tris, t, axis=0))
    assert tri_set(r.triangles) == tri_set(tris) and r.flips == 0 and r.triangles_added == 1
    # the whole star of an interior vertex removed: polygon hole plus an unused point
    counts = np.bincount(tris.reshape(-1), minlength=len(pts))
    hull = set(oracle.boundary_edges(tris))
    hull_v = {v for e in hull for v in e}
    v = next(int(i) for i in np.argsort(-counts) if int(i) not in hull_v)
    holed = tris[~(tris == v).any(axis=1)]
    r = repair(pts, holed)
    assert r.inserted_points == 1 and tri_set(r.triangles) == tri_set(tris)
    assert_stats(pts, holed, r)


def test_holes_touching_at_a_vertex():
    """Two holes sharing one vertex (a pinch in the boundary loops)."""
    pts, tris = meshgen.jittered_grid(8, 8, 0.2, 1)
    v = 3 * 8 + 3
    star = np.flatnonzero((tris == v).any(axis=1))
    # remove two non-adjacent triangles of v's star: holes touch only at v
    a = int(star[0])
    shared = lambda s, t: len(set(tris[s].tolist()) & set(tris[t].tolist()))  # noqa: E731
    b = next(int(s) for s in star[1:] if shared(a, s) == 1)
    holed = np.delete(tris, [a, b], axis=0)
    r = repair(pts, holed)
    assert tri_set(r.triangles) == tri_set(tris)
    assert_delaunay(pts, r)


def test_unused_points_inserted_everywhere():
    pts, tris = meshgen.grid(6, 6, seed=1)  # integer coordinates 0..5
    extra = np.array(
        [
            [1.5, 0.0],  # on a hull edge
            [1.5, 1.5],  # on an interior diagonal or inside a cell
            [0.5, 1.0],  # on an interior axis-parallel edge
            [2.25, 3.75],  # strictly inside
            [6.0, 0.0],  # outside, collinear with the bottom hull edge
            [-1.0, -1.0],  # outside a corner
            [2.5, 9.0],  # far outside, sees several hull edges
        ]
    )
    P = np.vstack([pts, extra])
    r = repair(P, tris)
    assert r.inserted_points == len(extra) and len(r.unused_points) == 0
    assert_delaunay(P, r)
    assert_stats(P, tris, r)


def test_unused_points_random():
    pts, tris = meshgen.random_delaunay(300, 9)
    keep = tris[pts[tris].mean(axis=1)[:, 0] < 0.5]  # half of the mesh
    r = repair(pts, keep)
    assert tri_set(r.triangles) == tri_set(tris)
    assert_delaunay(pts, r)
    assert_stats(pts, keep, r)


def test_several_components_rebuild():
    p, t = meshgen.random_delaunay(40, 3)
    P = np.vstack([p, p + [3.0, 0.0]])
    T = np.vstack([t, t + len(p)])
    r = repair(P, T)
    assert r.rebuilt and "components" in r.rebuild_reason
    assert tri_set(r.triangles) == tri_set(meshgen.scipy_delaunay(P))
    assert_stats(P, T, r)


def test_cocircular_grid_unchanged():
    for seed in range(3):
        pts, tris = meshgen.grid(9, 7, seed=seed)
        r = repair(pts, tris)
        assert r.flips == 0 and np.array_equal(r.triangles, tris)
        pts, tris = meshgen.grid(6, 6, seed=seed, divisor=10)
        r = repair(pts, tris)
        assert r.flips == 0 and np.array_equal(r.triangles, tris)


def test_cocircular_grid_minimal_change():
    """Flips away from a grid repair only the broken cells: every cocircular cell diagonal kept."""
    pts, tris = meshgen.grid(8, 8, seed=5)
    bad = flipped(pts, tris, 12, 2)
    r = repair(pts, bad)
    assert_delaunay(pts, r)
    # input triangles that were grid half-cells are all still there
    half_cells = tri_set(bad) & tri_set(tris)
    assert half_cells <= tri_set(r.triangles)


def test_extreme_coordinates_use_exact_fallbacks():
    """The C kernels leave such predicates to Python (exact fallbacks); the numpy engine's kernels are exact."""
    from delcheck.engine import core

    def fell_back(r):
        return r.exact_fallbacks > 0 if core() is not None else r.exact_fallbacks == 0

    rng = np.random.default_rng(0)
    # in-circle undecided by the C kernels: 1e-100 cluster with 1e100 points
    p = np.vstack([rng.uniform(-1, 1, (15, 2)) * 1e-100, [[1e100, 0], [-1e100, 1e100], [0, -1e100]]])
    r = repair(p, meshgen.sweep_triangulation(p))
    assert fell_back(r)
    assert_delaunay(p, r)
    # orientation undecided: 1e-300 with 1e300 (Python sweep and walk)
    q = np.vstack([rng.uniform(-1, 1, (15, 2)) * 1e-300, [[1e300, 0], [-1e300, 1e300], [0, -1e300]]])
    r = repair(q)
    assert fell_back(r)
    assert_delaunay(q, r)
    sweep = meshgen.sweep_triangulation(q)
    r = repair(q, sweep[: len(sweep) // 2])
    assert fell_back(r) and r.inserted_points > 0
    assert_delaunay(q, r)


# --------------------------------------------------------------------------
# constrained mode


@pytest.mark.parametrize("seed", [0, 1])
def test_constrained_cdt_input_unchanged(seed):
    pts, tris, segs = meshgen.square_with_segments(seed, 50)
    r = repair(pts, tris, segs, mode="constrained")
    assert r.flips == 0 and np.array_equal(r.triangles, tris)
    assert r.source_triangles.tolist() == list(range(len(tris)))
    for make in (meshgen.l_shape, meshgen.square_with_hole):
        p, t, s = make()
        r = repair(p, t, s, mode="constrained")
        assert r.flips == 0 and np.array_equal(r.triangles, t)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_constrained_repair_gives_triangle_cdt(seed):
    pts, tris, segs = meshgen.square_with_segments(seed, 60)
    bad = flipped(pts, tris, 50, seed, fixed=segs)
    r = repair(pts, bad, segs, mode="constrained")
    assert tri_set(r.triangles) == tri_set(tris)  # Triangle's CDT
    fixed = [tuple(s) for s in segs.tolist()]
    assert oracle.non_delaunay_edges(pts, r.triangles, fixed=fixed) == []
    assert {tuple(sorted(s)) for s in fixed} <= edge_set(r.triangles)
    assert set(oracle.boundary_edges(r.triangles)) == set(oracle.boundary_edges(bad))
    assert_stats(pts, bad, r)
    # the default mode on the same input ignores the constraints
    d = repair(pts, bad, segs)
    assert tri_set(d.triangles) == tri_set(meshgen.scipy_delaunay(pts))


def test_constrained_keeps_domain_of_non_convex_input():
    for make in (meshgen.l_shape, meshgen.square_with_hole):
        p, t, s = make()
        bad = flipped(p, t, 30, 1, fixed=s)
        r = repair(p, bad, mode="constrained")  # no lines: only the boundary is fixed
        assert oracle.area2(p, r.triangles) == oracle.area2(p, t)
        assert set(oracle.boundary_edges(r.triangles)) == set(oracle.boundary_edges(t))
        assert oracle.non_delaunay_edges(p, r.triangles) == []
        assert r.check.valid and not r.check.non_delaunay_edges


def test_constrained_unused_points():
    pts, tris, segs = meshgen.square_with_hole()
    extra = np.array(
        [
            [0.513, 0.5137],  # inside the domain
            [1.5, 1.5],  # inside the hole: stays unused
            [-1.0, -1.0],  # outside the square: stays unused
            [1.5317, 1.0],  # on the hole's boundary: inserted, splits a boundary segment
            [3.0, 1.737],  # on the outer boundary: inserted, splits a segment
            [2.537, 0.2531],  # inside
        ]
    )
    P = np.vstack([pts, extra])
    n = len(pts)
    r = repair(P, tris, segs, mode="constrained")
    assert sorted(r.unused_points.tolist()) == [n + 1, n + 2]
    assert r.inserted_points == 4
    lines = [tuple(x) for x in r.lines.tolist()]
    assert len(lines) == len(segs) + 2
    assert set(lines) <= edge_set(r.triangles)
    assert oracle.non_delaunay_edges(P, r.triangles, fixed=lines) == []
    assert oracle.area2(P, r.triangles) == oracle.area2(pts, tris)
    assert_stats(P, tris, r)
    # the default mode inserts all of them and fills the hole
    d = repair(P, tris, segs)
    assert len(d.unused_points) == 0
    assert_delaunay(P, d)


def test_constrained_lines_must_be_edges():
    pts, tris, segs = meshgen.square_with_segments(0, 30)
    with pytest.raises(InvalidMeshError, match="not edges"):
        repair(
            pts, tris, np.array([[8, 20]]) if (8, 20) not in edge_set(tris) else np.array([[8, 21]]), mode="constrained"
        )
    with pytest.raises(InvalidMeshError):
        repair(pts, tris, np.array([[0, len(pts)]]), mode="constrained")
    with pytest.raises(UsageError):
        repair(pts, tris, segs, mode="constrained", rebuild=True)


# --------------------------------------------------------------------------
# errors


def test_invalid_inputs():
    with pytest.raises(InvalidMeshError, match="collinear"):
        repair(np.array([[0.0, 0.0], [1.0, 1.0], [2.0, 2.0], [3.0, 3.0]]))
    with pytest.raises(InvalidMeshError, match="at least 3"):
        repair(np.array([[0.0, 0.0], [1.0, 1.0]]))
    with pytest.raises(InvalidMeshError, match="at least 3"):
        repair(np.array([[0.0, 0.0], [1.0, 1.0], [0.0, 0.0]]), merge_duplicates=True)
    with pytest.raises(InvalidMeshError, match="NaN"):
        repair(np.array([[0.0, 0.0], [1.0, np.nan], [0.0, 1.0]]))
    pts, tris = meshgen.random_delaunay(30, 0)
    with pytest.raises(InvalidMeshError, match="^non_manifold_edges|^folded_edges|^overlapping"):
        repair(pts, np.vstack([tris, tris[:1]]))
    with pytest.raises(InvalidMeshError, match="^index_out_of_range"):
        repair(pts, np.vstack([tris, [[0, 1, 99]]]))
    r = repair(pts, np.vstack([tris, [[0, 1, 99]]]), rebuild=True)
    assert r.rebuilt and tri_set(r.triangles) == tri_set(tris)
    with pytest.raises(UsageError):
        repair(pts, tris, mode="nope")
    with pytest.raises(UsageError):
        repair(pts[:, :1], tris)


def test_duplicates():
    pts, tris = meshgen.random_delaunay(40, 2)
    P = np.vstack([pts, pts[:3]])
    # Unused copies of used vertices are one point with them (issue 11): kept, unused, not inserted.
    for r in (repair(P, tris), repair(P)):
        assert tri_set(r.triangles) == tri_set(tris) and len(r.unused_points) == 0
        assert r.vertex_map[len(pts) :].tolist() == [0, 1, 2] and r.check.duplicate_points == [
            [40, 0],
            [41, 1],
            [42, 2],
        ]
        assert np.array_equal(r.points.view(np.uint64), P.view(np.uint64))
    assert repair(P, tris).inserted_points == 0
    # two used copies of vertex 0 (a seam) stay an error without merging
    T = tris.copy()
    around = np.flatnonzero((T == 0).any(axis=1))[1:]
    T[around] = np.where(T[around] == 0, len(pts), T[around])
    with pytest.raises(InvalidMeshError, match="duplicate_points.*--merge-duplicates"):
        repair(P, T)
    # a triangle using the duplicate copy of vertex 0
    T = tris.copy()
    T[T == 0] = len(pts)
    r = repair(P, T, merge_duplicates=True)
    assert tri_set(r.triangles) == tri_set(tris)
    assert r.vertex_map[len(pts)] == 0 and len(r.unused_points) == 0
    r = repair(P, merge_duplicates=True)
    assert tri_set(r.triangles) == tri_set(tris)


def test_self_check_failure_raises(monkeypatch):
    import delcheck.engine as engine

    pts, tris = meshgen.random_delaunay(30, 0)
    real = check_module.verify
    monkeypatch.setattr(engine, "COMPILED_MIN_TRIANGLES", 10**12)  # no compiled shortcut: verify decides

    def lying_verify(*args, **kwargs):
        report = real(*args, **kwargs)
        report.delaunay = False
        return report

    monkeypatch.setattr(check_module, "verify", lying_verify)
    with pytest.raises(InternalError):
        repair(pts, flipped(pts, tris, 5, 0))


# --------------------------------------------------------------------------
# property tests


@st.composite
def random_mesh(draw):
    seed = draw(st.integers(0, 2**32 - 1))
    n = draw(st.integers(4, 60))
    rng = np.random.default_rng(seed)
    pts = rng.uniform(-1, 1, (n, 2)) * draw(st.sampled_from([1e-8, 1.0, 1e8]))
    return pts, seed


@given(random_mesh(), st.integers(0, 40), st.booleans())
@settings(max_examples=25)
def test_property_random_points(mesh, n_flips, drop):
    pts, seed = mesh
    tris = meshgen.sweep_triangulation(pts) if seed % 2 else meshgen.scipy_delaunay(pts)
    bad = flipped(pts, tris, n_flips, seed)
    if drop and len(bad) > 2:  # leave some points unused / open concavities
        bad = bad[: len(bad) // 2 + 1]
    r = repair(pts, bad)
    assert tri_set(r.triangles) == tri_set(meshgen.triangle_delaunay(pts)[1])
    assert_delaunay(pts, r)
    assert_stats(pts, bad, r)
    again = repair(pts, r.triangles)
    assert again.flips == 0 and np.array_equal(again.triangles, r.triangles)


@st.composite
def grid_points(draw):
    cells = draw(st.sets(st.tuples(st.integers(0, 7), st.integers(0, 7)), min_size=3, max_size=40))
    pts = np.array(sorted(cells), dtype=np.float64)
    pts *= draw(st.sampled_from([1.0, 0.1, 2.0**-30, 3.0e20]))
    return pts


def _collinear(pts):
    p0, p1 = pts[0], pts[1]
    return all(oracle.orient(p0, p1, p) == 0 for p in pts)


@given(grid_points(), st.integers(0, 2**16), st.integers(0, 30))
@settings(max_examples=30)
def test_property_integer_grids(pts, seed, n_flips):
    """Many exactly cocircular and collinear points: any DT is fine, but it must be one."""
    if _collinear(pts):
        with pytest.raises(InvalidMeshError):
            repair(pts)
        return
    sweep = flipped(pts, meshgen.sweep_triangulation(pts), n_flips, seed)
    r = repair(pts, sweep)
    assert_delaunay(pts, r)
    assert_stats(pts, sweep, r)
    again = repair(pts, r.triangles)
    assert again.flips == 0 and np.array_equal(again.triangles, r.triangles)
    b = repair(pts)
    assert_delaunay(pts, b)
    a, fa = _lawson(pts, sweep)
    ref, fr = _lawson_reference(pts, sweep)
    assert np.array_equal(a, ref) and fa == fr


@given(st.integers(3, 24), st.integers(1, 3), st.integers(0, 2**16), st.booleans())
@settings(max_examples=20)
def test_property_cocircular_rings(n, rings, seed, center):
    rng = np.random.default_rng(seed)
    parts = [
        meshgen.circle_points(n, radius=float(k), phase=float(rng.uniform(0, 6.3)), with_center=False)
        for k in range(1, rings + 1)
    ]
    if center:
        parts.append(np.zeros((1, 2)))
    pts = np.vstack(parts)
    if len({tuple(p) for p in pts.tolist()}) < len(pts):
        return
    tris = flipped(pts, meshgen.sweep_triangulation(pts), 20, seed)
    r = repair(pts, tris)
    assert_delaunay(pts, r)
    again = repair(pts, r.triangles)
    assert again.flips == 0 and np.array_equal(again.triangles, r.triangles)


@given(st.integers(0, 2**16), st.integers(0, 40), st.integers(0, 8))
@settings(max_examples=15)
def test_property_constrained(seed, n_flips, n_extra):
    pts, tris, segs = meshgen.square_with_segments(seed, 30)
    fixed = [tuple(s) for s in segs.tolist()]
    bad = flipped(pts, tris, n_flips, seed, fixed=fixed)
    rng = np.random.default_rng(seed)
    P = np.vstack([pts, rng.uniform(-0.5, 3.5, (n_extra, 2))])
    r = repair(P, bad, segs, mode="constrained")
    lines = [tuple(x) for x in r.lines.tolist()]
    assert set(lines) <= edge_set(r.triangles)
    assert oracle.non_delaunay_edges(P, r.triangles, fixed=lines) == []
    assert oracle.area2(P, r.triangles) == oracle.area2(pts, tris)
    outside = [int(i) for i in range(len(pts), len(P)) if not (0 <= P[i, 0] <= 3 and 0 <= P[i, 1] <= 3)]
    assert r.unused_points.tolist() == outside
    if n_extra == 0:
        assert tri_set(r.triangles) == tri_set(tris)
    again = repair(P, r.triangles, r.lines, mode="constrained")
    assert again.flips == 0 and np.array_equal(again.triangles, r.triangles)


# --------------------------------------------------------------------------
# the large-mesh paths, forced on small meshes: flips seeded from the check's
# failing edges and tracked for the statistics; far from Delaunay, the rebuild
# by incremental insertion put into the input's slots; the second thread


@contextmanager
def large_paths(far_flips_per_vertex=None, speculate=None, far_hint=None):
    """Small meshes take the paths of large ones; yields the list of far-path outcomes (True: used).

    ``speculate``: force the second thread on or off; ``far_hint``: force the
    hint that skips the flips on or off (None: the real ones).
    """
    import delcheck.engine as dispatch

    calls = []
    real = inplace.place_rebuilt

    def spy(*args, **kwargs):
        out = real(*args, **kwargs)
        calls.append(out is not None)
        return out

    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(dispatch, "COMPILED_MIN_TRIANGLES", 0)
        mp.setattr(dispatch, "REPAIR_LARGE_TRIANGLES", 0)
        mp.setattr(inplace, "place_rebuilt", spy)
        if far_flips_per_vertex is not None:
            mp.setattr(far_path, "FAR_FLIPS_PER_VERTEX", far_flips_per_vertex)
        if speculate is not None:
            mp.setattr(cpu, "second_core_idle", lambda: speculate)
        if far_hint is not None:
            mp.setattr(far_path, "looks_far", lambda *a: far_hint)
        yield calls


def grid_delaunay_edges(pts, triangles):
    """Edges of a unit grid's triangulation that are Delaunay edges: unit sides and cell diagonals."""
    out = set()
    for u, v in edge_set(triangles):
        d = np.abs(pts[u] - pts[v])
        if d.max() == 1 and d.min() in (0, 1):
            out.add((u, v))
    return out


@pytest.mark.parametrize("seed", [0, 1])
def test_seeded_flips_match_the_references(seed):
    pts, tris = meshgen.random_delaunay(400, seed)
    bad = flipped(pts, tris, 150, seed + 3)
    with large_paths(speculate=False) as calls:
        r = repair(pts, bad)
    assert calls == []  # few flips: no rebuild
    assert tri_set(r.triangles) == tri_set(tris)
    assert_delaunay(pts, r)
    assert_stats(pts, bad, r)
    assert r.flips >= r.edges_changed > 0
    # an already Delaunay input is left alone, slot for slot
    with large_paths(speculate=False):
        again = repair(pts, r.triangles)
    assert again.flips == 0 and np.array_equal(again.triangles, r.triangles)
    assert again.source_triangles.tolist() == list(range(len(r.triangles)))


def test_far_from_delaunay_rebuilds_into_the_input_slots():
    pts = meshgen.random_points(3000, 12)
    sweep = meshgen.sweep_triangulation(pts)
    with large_paths(speculate=False) as calls:
        r = repair(pts, sweep)
    assert calls == [True]
    assert not r.rebuilt and r.flips == 0  # far at a glance: not one flip tried
    with large_paths(speculate=False):  # scaled exactly, far from 1: the same result
        tiny = repair(pts * 2.0**-260, sweep)
    assert np.array_equal(tiny.triangles, r.triangles) and np.array_equal(tiny.source_triangles, r.source_triangles)
    assert tri_set(r.triangles) == tri_set(meshgen.scipy_delaunay(pts))
    assert_delaunay(pts, r)
    assert_stats(pts, sweep, r)
    kept = np.flatnonzero(r.source_triangles >= 0)
    assert len(kept) and np.array_equal(r.source_triangles[kept], kept)
    assert np.array_equal(r.triangles[kept], meshgen.ccw(pts, sweep)[kept])  # same slot, same vertex order
    # the same answer as flipping all the way, and deterministic
    flips_only = repair(pts, sweep)
    assert tri_set(flips_only.triangles) == tri_set(r.triangles)
    assert flips_only.edges_changed == r.edges_changed
    assert np.array_equal(flips_only.source_triangles >= 0, r.source_triangles >= 0)
    with large_paths(speculate=False):
        r2 = repair(pts, sweep)
    assert np.array_equal(r2.triangles, r.triangles) and np.array_equal(r2.source_triangles, r.source_triangles)
    # without the hint, the flips find out (and give up), to the same result
    with large_paths(speculate=False, far_hint=False) as calls:
        r3 = repair(pts, sweep)
    assert calls == [True] and 0 < r3.flips < r3.edges_changed
    assert np.array_equal(r3.triangles, r.triangles) and np.array_equal(r3.source_triangles, r.source_triangles)


def test_far_path_that_fails_hands_back_to_the_flips(monkeypatch):
    """If the rebuild cannot be used (here: reconcile undecided), the paused flips go on intact."""
    patch_kernel(monkeypatch, "reconcile", lambda *args: (kernels().BUILD_UNDECIDED, 0))
    monkeypatch.setattr(far_path, "FAR_FAILING_FRACTION", 0.0)
    pts, grid_tris = meshgen.grid(12, 10, seed=1)
    bad = flipped(pts, grid_tris, 25, 1)
    for far in (True, False):  # at a glance (flips not begun), and after a paused probe
        with large_paths(far_flips_per_vertex=0.0, speculate=False, far_hint=far) as calls:
            r = repair(pts, bad)
        assert calls == [False]
        assert_delaunay(pts, r)
        assert_stats(pts, bad, r)
        assert grid_delaunay_edges(pts, bad) <= edge_set(r.triangles)


def test_far_path_when_the_check_gives_no_signs():
    """A clockwise triangle sends the check down its step-by-step path: the signs are computed here."""
    pts = meshgen.random_points(2000, 21)
    sweep = meshgen.sweep_triangulation(pts)
    dt = tri_set(meshgen.scipy_delaunay(pts))
    kept = [i for i, t in enumerate(sweep.tolist()) if tuple(sorted(t)) in dt]
    cw = kept[:3] + [5]
    sweep[cw] = sweep[cw][:, [0, 2, 1]]
    for far in (True, False):
        with large_paths(speculate=False, far_hint=far) as calls:
            r = repair(pts, sweep)
        assert calls == [True]
        assert any(f.code == "reoriented_triangles" for f in r.findings)
        assert tri_set(r.triangles) == dt
        assert_delaunay(pts, r)  # every output triangle counter-clockwise
        assert_stats(pts, sweep, r)
        assert (r.source_triangles[kept[:3]] == kept[:3]).all()


@pytest.mark.parametrize("seed", [0, 3])
def test_far_path_on_cocircular_points_keeps_the_input_choices(seed):
    """A rebuild that met cocircular points takes in every input edge that is a Delaunay edge."""
    pts, grid_tris = meshgen.grid(12, 10, seed=seed)
    sweep = flipped(pts, meshgen.sweep_triangulation(pts), 30, seed)
    with large_paths(far_flips_per_vertex=0.01, speculate=False) as calls:
        r = repair(pts, sweep)
    assert calls == [True]
    assert_delaunay(pts, r)
    assert_stats(pts, sweep, r)
    assert grid_delaunay_edges(pts, sweep) <= edge_set(r.triangles)
    # an input that is a grid with a few cells broken: all its other cells' diagonals are kept
    bad = flipped(pts, grid_tris, 25, seed)
    with large_paths(far_flips_per_vertex=0.0, speculate=False) as calls:
        r = repair(pts, bad)
    assert calls == [True] and r.flips > 0
    assert_delaunay(pts, r)
    assert_stats(pts, bad, r)
    assert grid_delaunay_edges(pts, bad) <= edge_set(r.triangles)
    assert tri_set(bad) & tri_set(grid_tris) <= tri_set(r.triangles)
    # 12 points on an empty circle (a Delaunay 12-gon) amid others: the input's chords of it are kept
    ring = np.array(
        [[5.0, 0], [0, 5], [-5, 0], [0, -5]]
        + [[sx * a, sy * b] for a, b in ((3, 4), (4, 3)) for sx in (1, -1) for sy in (1, -1)]
    )
    outer = meshgen.circle_points(9, radius=13.0, phase=0.3 + seed, with_center=False)
    pts = np.vstack([ring, outer])
    dt = meshgen.scipy_delaunay(pts)
    for t in (flipped(pts, dt, 8, seed), flipped(pts, dt, 20, seed + 1)):
        with large_paths(far_flips_per_vertex=0.0, speculate=False) as calls:
            r = repair(pts, t)
        assert_delaunay(pts, r)
        assert_stats(pts, t, r)
        chords = {(u, v) for u, v in edge_set(t) if u < 12 and v < 12}
        assert chords <= edge_set(r.triangles)


def test_speculative_rebuild_gives_the_same_result():
    pts = meshgen.random_points(2500, 4)
    sweep = meshgen.sweep_triangulation(pts)
    with large_paths(speculate=True) as calls:
        a = repair(pts, sweep)
    with large_paths(speculate=False):
        b = repair(pts, sweep)
    assert calls == [True]
    assert np.array_equal(a.triangles, b.triangles) and np.array_equal(a.source_triangles, b.source_triangles)
    assert a.edges_changed == b.edges_changed
    # cocircular points (the build is finished in the second thread, then reconciled): the same too
    ring = np.array(
        [[5.0, 0], [0, 5], [-5, 0], [0, -5]]
        + [[sx * a, sy * b] for a, b in ((3, 4), (4, 3)) for sx in (1, -1) for sy in (1, -1)]
    )
    P = np.vstack([ring, meshgen.circle_points(9, radius=13.0, phase=0.3, with_center=False)])
    t = flipped(P, meshgen.scipy_delaunay(P), 20, 1)
    out = []
    for speculate in (True, False):
        with large_paths(far_flips_per_vertex=0.0, speculate=speculate, far_hint=True) as calls:
            out.append(repair(P, t))
        assert calls == [True]
    assert np.array_equal(out[0].triangles, out[1].triangles) and out[0].flips == out[1].flips > 0
    assert_delaunay(P, out[0])
    # near Delaunay (even if it looked far): the speculation is cancelled, the flips' result stands
    pts, tris = meshgen.random_delaunay(500, 2)
    bad = flipped(pts, tris, 40, 2)
    with large_paths(speculate=True, far_hint=True) as calls:
        c = repair(pts, bad)
    assert calls == [] and tri_set(c.triangles) == tri_set(tris) and c.flips > 0
    assert_stats(pts, bad, c)
    # the hint: an input full of obtuse triangles looks far from Delaunay
    assert far_path.looks_far(pts, meshgen.sweep_triangulation(pts))
    assert not far_path.looks_far(pts, tris) and not far_path.looks_far(pts, bad)
    assert not far_path.looks_far(pts, np.array([[0, 1, len(pts)]]))
    # invalid input (duplicate points): the error, and no thread left behind
    import threading

    P = np.vstack([pts, pts[:2]])
    seam = tris.copy()
    around = np.flatnonzero((tris == 0).any(axis=1))
    assert len(around) > 1
    seam[around[0]] = np.where(tris[around[0]] == 0, len(pts), tris[around[0]])
    with large_paths(speculate=True, far_hint=True), pytest.raises(InvalidMeshError, match="duplicate"):
        repair(P, seam)  # vertex 0 and its copy both used
    assert not any(t.name == "delcheck-rebuild" for t in threading.enumerate())
    # unused copies of vertices 0 and 1 (issue 11): the far path builds on the used copies, as the flips do
    with large_paths(speculate=True, far_hint=True):
        far = repair(P, bad)
    with large_paths(speculate=False, far_hint=False):
        near = repair(P, bad)
    assert tri_set(far.triangles) == tri_set(near.triangles) == tri_set(tris) and len(far.unused_points) == 0
    assert not any(t.name == "delcheck-rebuild" for t in threading.enumerate())


def test_statistics_beside_the_self_check():
    """On large meshes with a second core, the statistics run while the self-check does."""
    pts, tris = meshgen.random_delaunay(300, 6)
    bad = flipped(pts, tris, 60, 6)
    with large_paths(speculate=True):
        r = repair(pts, bad)
    assert_stats(pts, bad, r)
    assert r.timings["stats"] > 0 and r.timings["self_check"] > 0


def corruptions(points, triangles):
    """Broken versions of a Delaunay triangulation, each one thing wrong."""
    t = np.array(triangles)
    yield "a flipped edge", flipped(points, t, 1, 3)
    cw = t.copy()
    cw[7, [1, 2]] = cw[7, [2, 1]]
    yield "a clockwise triangle", cw
    yield "a triangle twice", np.vstack([t, t[3:4]])
    yield "a triangle missing", np.delete(t, 5, axis=0)
    other = t.copy()
    other[0, 0] = t[1][~np.isin(t[1], t[0])][0]
    yield "a vertex replaced", other
    yield "a vertex out of range", np.where(t == t.max(), len(points), t)


def corrupting(monkeypatch, bad):
    """Make repair's result ``bad`` (whatever it computed), to see the self-check catch it."""
    import dataclasses

    real = driver.repair_in_place

    def wrong(*args, **kwargs):
        return dataclasses.replace(real(*args, **kwargs), triangles=bad)

    monkeypatch.setattr(driver, "repair_in_place", wrong)


@pytest.mark.parametrize("speculate", [False, True])
def test_self_check_catches_a_broken_result(monkeypatch, speculate):
    """Both checks (the one on the input's hull for large meshes, verify) reject every corruption."""
    import threading

    pts, tris = meshgen.random_delaunay(300, 7)
    bad_in = flipped(pts, tris, 40, 7)
    for large in (False, True):
        with large_paths(speculate=speculate) if large else nullcontext():
            good = repair(pts, bad_in)
            if large:  # the check on the input's hull accepts the true result, with verify's counts
                report = selfcheck.check_on_hull(pts, good.triangles, input_hull_keys(tris, pts))
                full = check_module.verify(pts, good.triangles)
                assert report is not None and full.delaunay
                for key in (
                    "valid",
                    "delaunay",
                    "boundary_is_convex_hull",
                    "interior_edges",
                    "cocircular_edges",
                    "unused_points",
                    "non_delaunay_edges",
                    "findings",
                ):
                    assert getattr(report, key) == getattr(full, key), key
            for what, broken in corruptions(pts, good.triangles):
                with monkeypatch.context() as mp:
                    corrupting(mp, broken)
                    with pytest.raises(InternalError):
                        repair(pts, bad_in)
                    if large:
                        assert selfcheck.check_on_hull(pts, broken, input_hull_keys(tris, pts)) is None, what
    assert not any(t.name.startswith("delcheck-") for t in threading.enumerate())


def staged_events(mp, directory):
    """Record each commit and discard of a staged write: (event, staged file's name, the directory's names)."""
    from delcheck.io import StagedWrite

    events = []
    for name in ("commit", "discard"):
        real = getattr(StagedWrite, name)

        def spy(self, real=real, name=name):
            if name == "commit" or not self._done:
                events.append((name, self.path.name, sorted(p.name for p in directory.iterdir())))
            return real(self)

        mp.setattr(StagedWrite, name, spy)
    return events


@pytest.mark.parametrize("speculate", [False, True])
def test_repair_file_writes_during_the_check_and_renames_after(tmp_path, speculate):
    """The output is written under a temporary name (beside the check, with a second core) and renamed."""
    import meshio

    from delcheck import repair_file

    pts, tris = meshgen.random_delaunay(300, 8)
    bad = flipped(pts, tris, 40, 8)
    src = meshgen.write(tmp_path / "in.ply", pts, bad, "ply")
    out = tmp_path / "out.ply"
    seen = []
    real = driver.repair_arrays

    def spy(*args, **kwargs):
        r = real(*args, **kwargs)
        seen.append(r)
        return r

    listed = []
    real_in_place = driver.repair_in_place

    def listing(*args, **kwargs):
        listed.append(sorted(p.name for p in tmp_path.iterdir()))
        return real_in_place(*args, **kwargs)

    with large_paths(speculate=speculate), pytest.MonkeyPatch.context() as mp:
        mp.setattr(driver, "repair_arrays", spy)
        mp.setattr(driver, "repair_in_place", listing)
        events = staged_events(mp, tmp_path)
        summary = repair_file(src, out)
    assert listed == [["in.ply"]]  # nothing is created before there is a result to write
    # Renamed once: just before, the whole file is there under a temporary name beside OUT, and OUT is not.
    [(event, staged, names)] = events
    assert event == "commit" and staged.startswith(".out.ply.") and names == sorted(["in.ply", staged])
    r = seen[0]
    assert (
        summary.delaunay
        and summary.result is r
        and "write" in r.timings
        and isinstance(r.check, type(check_module.verify(pts, tris)))
    )
    back = meshio.read(out)
    assert np.array_equal(back.points[:, :2], pts) and np.array_equal(back.cells_dict["triangle"], r.triangles)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["in.ply", "out.ply"]  # no temporary left behind


@pytest.mark.parametrize("speculate", [False, True])
def test_repair_file_writes_nothing_when_the_check_fails(tmp_path, monkeypatch, speculate):
    """A broken result: InternalError, the target untouched (absent or as it was), no temporary file."""
    import threading

    from delcheck import repair_file
    from delcheck.errors import WriteError

    pts, tris = meshgen.random_delaunay(300, 9)
    bad = flipped(pts, tris, 40, 9)
    src = meshgen.write(tmp_path / "in.ply", pts, bad, "ply")
    before = src.read_bytes()
    good = repair(pts, bad).triangles
    for broken in (flipped(pts, good, 1, 2), np.delete(good, 3, axis=0)):
        with large_paths(speculate=speculate), monkeypatch.context() as mp:
            corrupting(mp, broken)
            events = staged_events(mp, tmp_path)
            with pytest.raises(InternalError):
                repair_file(src, tmp_path / "out.ply")
            with pytest.raises(InternalError):
                repair_file(src, src)  # in place: the input is left as it was
        assert sorted(p.name for p in tmp_path.iterdir()) == ["in.ply"] and src.read_bytes() == before
        # With a second core the file is written while the check runs, under a temporary name only,
        # and removed; without, it is never written. Never renamed over the target either way.
        assert [(event, staged.split(".")[1], staged.endswith(".tmp.ply")) for event, staged, _ in events] == (
            [("discard", "out", True), ("discard", "in", True)] if speculate else []
        )
        assert all(names == sorted(["in.ply", staged]) for _, staged, names in events), events
    # the write fails while the check runs: its error, and nothing left behind either
    with large_paths(speculate=speculate), monkeypatch.context() as mp:

        def failing(*args, **kwargs):
            raise WriteError("disk full")

        mp.setattr("delcheck.files.write_mesh", failing)
        with pytest.raises(WriteError, match="disk full"):
            repair_file(src, tmp_path / "out.ply")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["in.ply"]
    assert not any(t.name.startswith("delcheck-") for t in threading.enumerate())


def test_second_thread_only_when_a_core_was_idle(monkeypatch):
    """A second thread only when other processes left half a core or more free beside this one."""

    # (busy seconds of the machine, of this process) at times 1.0, 1.05, 2.0, 3.0
    samples = iter([(1.5, 1.0), (1.6, 1.05), (3.4, 1.9), (4.5, 2.8)])
    clock = iter([1.0, 1.05, 2.0, 3.0, 4.0, 5.0])
    start = cpu._CpuSample()
    start.when, start.times = 0.0, (0.5, 0.0)
    monkeypatch.setattr(cpu, "_last", start)
    monkeypatch.setattr(cpu, "cpu_times", lambda: next(samples))
    monkeypatch.setattr(cpu.time, "monotonic", lambda: next(clock))
    monkeypatch.setattr(os, "sched_getaffinity", lambda pid: {0, 1}, raising=False)
    monkeypatch.delenv("DELCHECK_THREADS", raising=False)
    assert cpu.second_core_idle()  # 1.0 busy seconds in 1 s, all this process's
    assert cpu.second_core_idle()  # 0.05 s later: the same answer
    assert not cpu.second_core_idle()  # others busy 0.95 s in 0.95 s
    assert cpu.second_core_idle()  # others 0.2 s in 1 s
    monkeypatch.setenv("DELCHECK_THREADS", "0")
    assert not cpu.second_core_idle()
    monkeypatch.setattr(os, "sched_getaffinity", lambda pid: {0}, raising=False)
    monkeypatch.setenv("DELCHECK_THREADS", "2")
    assert not cpu.second_core_idle()  # one core
    # no /proc/stat: the load average decides
    monkeypatch.delenv("DELCHECK_THREADS")
    monkeypatch.setattr(os, "sched_getaffinity", lambda pid: {0, 1}, raising=False)
    monkeypatch.setattr(cpu, "cpu_times", lambda: None)
    monkeypatch.setattr(os, "getloadavg", lambda: (1.7, 1.0, 1.0))
    assert not cpu.second_core_idle()
    monkeypatch.setattr(os, "getloadavg", lambda: (0.9, 1.0, 1.0))
    assert cpu.second_core_idle()


def pair(triangles, points):
    from delcheck.mesh import pair_halfedges

    return pair_halfedges(np.asarray(triangles, dtype=np.int64), len(points)).halfedges


def input_hull_keys(triangles, points):
    """The boundary half-edges of a valid counter-clockwise input, as the self-check compares them."""
    return selfcheck.boundary_keys(np.asarray(triangles), pair(triangles, points), len(points))


@given(st.integers(0, 2**16), st.integers(0, 60), st.sampled_from([None, 0.0]))
@settings(max_examples=20, deadline=None)
def test_property_large_paths(seed, n_flips, far):
    rng = np.random.default_rng(seed)
    if seed % 3 == 0:
        pts, _ = meshgen.grid(int(rng.integers(3, 9)), int(rng.integers(3, 9)), seed=seed)
        tris = meshgen.sweep_triangulation(pts)
    else:
        pts = meshgen.random_points(int(rng.integers(5, 120)), seed)
        tris = meshgen.sweep_triangulation(pts) if seed % 2 else meshgen.scipy_delaunay(pts)
    bad = flipped(pts, tris, n_flips, seed)
    with large_paths(far_flips_per_vertex=far, speculate=False):
        r = repair(pts, bad)
    assert_delaunay(pts, r)
    assert_stats(pts, bad, r)
    if seed % 3:
        assert tri_set(r.triangles) == tri_set(meshgen.triangle_delaunay(pts)[1])
    else:
        assert grid_delaunay_edges(pts, bad) <= edge_set(r.triangles)


@pytest.mark.parametrize("rk", kernel_modules(), ids=lambda k: k.__name__)
def test_rebuild_kernel(rk):
    def build(p, ids=None, cancel=0, index=np.int32):
        p = np.ascontiguousarray(p, dtype=np.float64)
        ids = np.arange(len(p)) if ids is None else ids
        T, H, m, order, _, status, degenerate = rk.rebuild(
            p[:, 0].copy(), p[:, 1].copy(), ids, np.array([cancel]), np.zeros(0, dtype=index)
        )
        if status != rk.BUILD_OK:
            return None, None, status, degenerate
        assert T.dtype == index
        tri, keys = rk.finish(T, H, m, order, np.int64(len(p)))
        return tri, keys, status, degenerate

    for seed in range(3):
        p = meshgen.random_points(2000, seed)
        tri, keys, status, degenerate = build(p)
        assert status == rk.BUILD_OK and not degenerate
        assert tri_set(tri) == tri_set(meshgen.scipy_delaunay(p))
        assert oracle.mesh_problems(p, tri) == []
        assert sorted(keys.tolist()) == sorted(u * len(p) + v for u, v in edge_set(tri))
        order = rk.insertion_order(p[:, 0].copy(), p[:, 1].copy(), np.arange(len(p)))
        assert sorted(order.tolist()) == list(range(len(p)))
    tri64 = build(p, index=np.int64)[0]
    assert np.array_equal(tri64, tri)
    # a subset of the points
    ids = np.arange(0, 2000, 3)
    tri, _, status, _ = build(p, ids)
    assert status == rk.BUILD_OK and tri_set(tri) == tri_set(ids[meshgen.scipy_delaunay(p[ids])])
    # cocircular and collinear points: a Delaunay triangulation, flagged degenerate
    g, _ = meshgen.grid(15, 9, seed=0)
    tri, _, status, degenerate = build(g)
    assert status == rk.BUILD_OK and degenerate
    assert oracle.mesh_problems(g, tri) == [] and oracle.is_delaunay(g, tri)
    assert oracle.area2(g, tri) == oracle.hull_area2(g)
    ring = np.array(
        [[5.0, 0], [0, 5], [-5, 0], [0, -5]]
        + [[sx * a, sy * b] for a, b in ((3, 4), (4, 3)) for sx in (1, -1) for sy in (1, -1)]
    )
    tri, _, status, degenerate = build(ring)  # 12 points exactly on one circle
    assert status == rk.BUILD_OK and degenerate and oracle.is_delaunay(ring, tri)
    # coordinates scaled exactly by extreme powers of two: the same verdicts
    for scale in (2.0**-250, 2.0**250):
        tri_s, _, status, degenerate = build(p * scale)
        assert status == rk.BUILD_OK and np.array_equal(tri_s, build(p)[0])
    # failures the caller handles
    assert build(np.array([[0.0, 0], [1, 1], [2, 2], [3, 3]]))[2] == rk.BUILD_COLLINEAR
    assert build(np.vstack([p, p[:1]]))[2] == rk.BUILD_DUPLICATE
    assert build(p, cancel=1)[2] == rk.BUILD_CANCELLED
    q = np.vstack([np.random.default_rng(0).uniform(-1, 1, (15, 2)) * 1e-300, [[1e300, 0], [-1e300, 1e300]]])
    if rk.__name__ == "delcheck._core":  # the C predicates give up there; the Python ones are exact
        assert build(q)[2] == rk.BUILD_UNDECIDED
    else:
        tri, _, status, _ = build(q)
        assert status == rk.BUILD_OK and oracle.mesh_problems(q, tri) == [] and oracle.is_delaunay(q, tri)


# --------------------------------------------------------------------------
# benchmark (not a test): python tests/test_repair.py 1e5 1e6


def _perturb_fast(points, triangles, fraction, seed):
    """Flip a random ``fraction`` of the interior edges (an independent set, strictly convex quads)."""
    from delcheck._repair_kernels import _flip
    from delcheck.mesh import pair_halfedges
    from delcheck.predicates import orient2d_scalar

    T = np.ascontiguousarray(triangles, dtype=np.int64).reshape(-1).tolist()
    H = pair_halfedges(triangles, len(points)).halfedges.tolist()
    px, py = points[:, 0].tolist(), points[:, 1].tolist()
    ids = np.arange(len(T))
    cand = ids[np.array(H) > ids]
    np.random.default_rng(seed).shuffle(cand)
    target = int(fraction * len(cand))
    used = [0] * (len(T) // 3)
    fixed, made, instack = [0] * len(T), [0] * len(T), [1] * len(T)  # (instack: nothing is pushed)
    done = 0
    for e in cand.tolist():
        if done >= target:
            break
        tw = H[e]
        if used[e // 3] or used[tw // 3]:
            continue
        a, b = T[e], T[e - 2 if e % 3 == 2 else e + 1]
        c, d = T[e + 2 if e % 3 == 0 else e - 1], T[tw + 2 if tw % 3 == 0 else tw - 1]
        if (
            orient2d_scalar(px[a], py[a], px[d], py[d], px[c], py[c]) > 0
            and orient2d_scalar(px[d], py[d], px[b], py[b], px[c], py[c]) > 0
        ):
            _flip(T, H, fixed, made, [], 0, instack, e, [], 0, False)
            used[e // 3] = used[tw // 3] = 1
            done += 1
    return np.array(T, dtype=np.int64).reshape(-1, 3), done


def _benchmark(n: int) -> None:
    rng = np.random.default_rng(0)
    pts = rng.uniform(0, 1, (n, 2))
    repair(pts[:500])  # load the compiled kernels

    def show(label, r, total):
        phases = ", ".join(f"{k} {v:.2f}" for k, v in r.timings.items())
        print(f"n={n:>8}  {label:<34} {total:6.2f} s  (flips {r.flips:>9}; {phases})")

    t = time.perf_counter()
    r = repair(pts)
    show("bare points (insertion)", r, time.perf_counter() - t)
    dt = r.triangles
    bad, k = _perturb_fast(pts, dt, 0.10, 1)
    t = time.perf_counter()
    r = repair(pts, bad)
    show(f"10% interior edges flipped ({k})", r, time.perf_counter() - t)
    sweep = meshgen.sweep_triangulation(pts) if n <= 20_000 else None
    if sweep is None:
        from delcheck._repair.work import Work

        order = np.lexsort((pts[:, 1], pts[:, 0]))
        w = Work(pts, np.zeros((0, 3), np.int64), np.zeros(0, np.int64), 2 * n)
        m = w.rk.sweep(order, w.px, w.py, w.T, w.H)
        sweep = w.T[: 3 * m].reshape(-1, 3).copy()
    t = time.perf_counter()
    r = repair(pts, sweep)
    show("x-sorted sweep triangulation", r, time.perf_counter() - t)


if __name__ == "__main__":
    for arg in sys.argv[1:] or ["1e5"]:
        _benchmark(int(float(arg)))


def test_far_input_is_validated_without_its_in_circle_signs(monkeypatch):
    """Far at a glance: the validation skips the signs, a sample's decide, the rebuild needs none."""
    import delcheck.validity as validity

    asked = []
    real_validate = validity.validate

    def spy(*args, **kwargs):
        asked.append(kwargs.get("signs", True))
        return real_validate(*args, **kwargs)

    monkeypatch.setattr(validity, "validate", spy)
    pts = meshgen.random_points(3000, 12)
    sweep = meshgen.sweep_triangulation(pts)
    assert (
        far_path.sample_failing(pts, meshgen.ccw(pts, sweep), real_validate(pts, sweep).mesh.halfedges)
        >= far_path.FAR_FAILING_FRACTION
    )
    with large_paths(speculate=False) as calls:
        r = repair(pts, sweep)
    assert asked == [False] and calls == [True] and r.flips == 0
    assert tri_set(r.triangles) == tri_set(meshgen.scipy_delaunay(pts))
    assert_delaunay(pts, r)
    assert_stats(pts, sweep, r)
    # the same slots, vertex orders and statistics as with the signs computed (the flips probe first)
    with large_paths(speculate=False, far_hint=False):
        s = repair(pts, sweep)
    assert asked[-1] is True
    assert np.array_equal(s.triangles, r.triangles) and np.array_equal(s.source_triangles, r.source_triangles)
    assert s.edges_changed == r.edges_changed
    # near Delaunay though it looked far: the sample sends it to the flips, with the exact signs
    pts, tris = meshgen.random_delaunay(500, 2)
    bad = flipped(pts, tris, 40, 2)
    assert far_path.sample_failing(pts, bad, real_validate(pts, bad).mesh.halfedges) < far_path.FAR_FAILING_FRACTION
    with large_paths(speculate=False, far_hint=True) as calls:
        c = repair(pts, bad)
    assert calls == [] and tri_set(c.triangles) == tri_set(tris) and c.flips > 0
    assert_stats(pts, bad, c)


@pytest.mark.parametrize("seed", [0, 3])
def test_far_input_without_signs_on_cocircular_points(monkeypatch, seed):
    """The sampled far path that meets cocircular points computes the signs then: input choices kept."""
    monkeypatch.setattr(far_path, "FAR_FAILING_FRACTION", 0.0)  # the sample always says far
    pts, grid_tris = meshgen.grid(12, 10, seed=seed)
    for t in (flipped(pts, meshgen.sweep_triangulation(pts), 30, seed), flipped(pts, grid_tris, 25, seed)):
        with large_paths(speculate=False, far_hint=True) as calls:
            r = repair(pts, t)
        assert calls == [True]
        assert_delaunay(pts, r)
        assert_stats(pts, t, r)
        assert grid_delaunay_edges(pts, t) <= edge_set(r.triangles)
        with large_paths(far_flips_per_vertex=0.0, speculate=False, far_hint=False):
            s = repair(pts, t)  # the signs from the validation: the same placement
        assert np.array_equal(s.triangles, r.triangles) and np.array_equal(s.source_triangles, r.source_triangles)
    # when the rebuild cannot be used, the flips go on from the exact signs
    patch_kernel(monkeypatch, "reconcile", lambda *args: (kernels().BUILD_UNDECIDED, 0))
    bad = flipped(pts, grid_tris, 25, seed)
    with large_paths(speculate=False, far_hint=True) as calls:
        r = repair(pts, bad)
    assert calls == [False] and r.flips > 0
    assert_delaunay(pts, r)
    assert_stats(pts, bad, r)
    assert grid_delaunay_edges(pts, bad) <= edge_set(r.triangles)


def test_check_without_the_in_circle_step():
    """``validate(signs=False)`` (and ``check_arrays(incircle=False)``): the rest exactly as with them."""
    from delcheck import _fastcheck
    from delcheck.validity import validate

    pts, tris = meshgen.random_delaunay(400, 9)
    bad = flipped(pts, tris, 50, 9)
    o1, h1, s1 = _fastcheck.check_arrays(pts, bad, parts=2)
    o2, h2, s2 = _fastcheck.check_arrays(pts, bad, parts=2, incircle=False)
    assert s2 is None and s1 is not None and np.array_equal(o1, o2) and np.array_equal(h1, h2)
    with large_paths():
        a, b = validate(pts, bad), validate(pts, bad, signs=False)
    assert a.halfedge_signs is not None and b.halfedge_signs is None
    assert np.array_equal(a.mesh.halfedges, b.mesh.halfedges) and a.boundary_is_convex_hull == b.boundary_is_convex_hull


@pytest.mark.parametrize("second", [False, True])
def test_check_threads_follow_the_free_core(monkeypatch, second):
    """The check's compiled pass splits over two threads only on a free core (not the speculation's)."""
    from delcheck import _fastcheck

    parts = []
    real = _fastcheck.check_arrays

    def spy(*args, **kwargs):
        parts.append(kwargs.get("parts"))
        return real(*args, **kwargs)

    monkeypatch.setattr(_fastcheck, "check_arrays", spy)
    pts, tris = meshgen.random_delaunay(400, 3)
    bad = flipped(pts, tris, 40, 3)
    with large_paths(speculate=second, far_hint=False):
        r = repair(pts, bad)
    assert tri_set(r.triangles) == tri_set(tris)
    # the validation's; the self-check of flips alone is _check_flips, over what changed
    assert parts == [2 if second else 1]
    parts.clear()
    with large_paths(speculate=second, far_hint=True):  # far: the speculation has the second core
        repair(pts, meshgen.sweep_triangulation(pts))
    assert parts == [1, 2 if second else 1]


# --------------------------------------------------------------------------
# the self-check of a result made by flips alone (_check_flips)


def _flip_consistently(T, H, e):
    """Flip interior edge ``e`` of flat triangles ``T`` with twins ``H``, keeping both consistent (in place)."""

    def nx(x):
        return x - 2 if x % 3 == 2 else x + 1

    def pv(x):
        return x + 2 if x % 3 == 0 else x - 1

    tw = int(H[e])
    ar, bl = pv(e), pv(tw)
    T[e], T[tw] = T[bl], T[ar]
    hbl, har = int(H[bl]), int(H[ar])
    H[e] = hbl
    if hbl >= 0:
        H[hbl] = e
    H[tw] = har
    if har >= 0:
        H[har] = tw
    H[ar], H[bl] = bl, ar


def _flips_check_inputs(seed):
    """Points, a repaired result and what repair handed to _check_flips for it."""
    pts, tris = meshgen.random_delaunay(300, seed)
    bad = flipped(pts, tris, 40, seed)
    seen = []
    real = selfcheck.check_flips

    def spy(*args):
        report = real(*args)
        seen.append((args, report))
        return report

    with large_paths(speculate=False), pytest.MonkeyPatch.context() as mp:
        mp.setattr(selfcheck, "check_flips", spy)
        r = repair(pts, bad)
    assert len(seen) == 1, "the flips-only path must use the incremental check"
    (points, triangles, halfedges, reference, hull_keys), report = seen[0]
    assert np.array_equal(reference[0], bad)  # the validated input, before the flips
    return pts, bad, r, report, (np.array(triangles), np.array(halfedges), reference, hull_keys)


@pytest.mark.parametrize("seed", [21, 22])
def test_check_flips_accepts_the_true_result_with_verify_counts(seed):
    pts, bad, r, report, _ = _flips_check_inputs(seed)
    full = check_module.verify(pts, r.triangles)
    assert report is not None and r.check is report and full.delaunay and r.flips > 0
    for key in (
        "valid",
        "delaunay",
        "boundary_is_convex_hull",
        "interior_edges",
        "cocircular_edges",
        "unused_points",
        "non_delaunay_edges",
        "findings",
    ):
        assert getattr(report, key) == getattr(full, key), key


def test_check_flips_counts_cocircular_edges_like_verify():
    """On a grid every diagonal is cocircular: reused signs and recomputed ones are both counted."""
    pts, _ = meshgen.grid(12, 12, seed=3)
    tris = meshgen.scipy_delaunay(pts)
    bad = flipped(pts, tris, 30, 3)
    seen = []
    real = selfcheck.check_flips
    with large_paths(speculate=False), pytest.MonkeyPatch.context() as mp:
        mp.setattr(selfcheck, "check_flips", lambda *a: seen.append(real(*a)) or seen[-1])
        r = repair(pts, bad)
    full = check_module.verify(pts, r.triangles)
    assert seen and seen[0] is not None and full.cocircular_edges > 0
    assert seen[0].cocircular_edges == full.cocircular_edges and seen[0].interior_edges == full.interior_edges


def test_check_flips_rejects_every_consistent_corruption():
    """Corruptions that keep the twins consistent, so only the geometry can tell."""
    pts, bad, r, report, (T, H, reference, hull_keys) = _flips_check_inputs(23)
    ref_tris, ref_signs = reference
    assert report is not None
    changed = np.flatnonzero((T != ref_tris).any(axis=1))
    unchanged = np.flatnonzero((T == ref_tris).all(axis=1))
    flat, n = T.reshape(-1), len(pts)

    def interior_edge_in(slots, other_slots):
        for e in range(len(flat)):
            f = H[e]
            if f > e and e // 3 in slots and f // 3 in other_slots:
                a, b, c, d = (
                    flat[e],
                    flat[e + 1 - 3 * (e % 3 == 2)],
                    flat[e - 1 + 3 * (e % 3 == 0)],
                    flat[f - 1 + 3 * (f % 3 == 0)],
                )
                # a convex quad, so the flip gives two counter-clockwise triangles
                if oracle.orient(pts[c], pts[d], pts[b]) > 0 and oracle.orient(pts[d], pts[c], pts[a]) > 0:
                    return e
        raise AssertionError("no such edge")

    def check(T2, H2):
        return selfcheck.check_flips(pts, T2.reshape(-1, 3), H2, reference, hull_keys)

    assert check(T.copy(), H.copy()) is not None
    for what, slots, others in (
        ("inside the changed region", set(changed), set(changed)),
        ("between two unchanged triangles", set(unchanged), set(unchanged)),
    ):
        T2, H2 = flat.copy(), H.copy()
        _flip_consistently(T2, H2, interior_edge_in(slots, others))
        assert check(T2, H2) is None, what  # the flipped edge is not Delaunay (general position)
    # the input itself, with its own twins: every row unchanged, its failing edges must not pass on reused signs
    assert (ref_signs == 1).any()
    assert selfcheck.check_flips(pts, ref_tris, pair(ref_tris, pts), reference, hull_keys) is None
    # twins that are not twins
    H2 = H.copy()
    e = int(np.flatnonzero(H2 >= 0)[5])
    H2[e], H2[H2[e]] = -1, -1
    assert check(T.copy(), H2) is None  # the boundary is no longer the hull
    H2 = H.copy()
    a, b = np.flatnonzero(H2 >= 0)[[3, 40]]
    H2[a], H2[b] = H2[b], H2[a]
    assert check(T.copy(), H2) is None
    # a vertex replaced, a clockwise triangle, an id out of range, other shapes
    T2 = T.copy()
    T2[changed[0], [1, 2]] = T2[changed[0], [2, 1]]
    assert check(T2, H.copy()) is None
    T2 = T.copy()
    T2[changed[1], 0] = n
    assert check(T2, H.copy()) is None
    assert selfcheck.check_flips(pts, T[:-1], H[:-3], reference, hull_keys) is None
    assert selfcheck.check_flips(pts, T, H[:-1], reference, hull_keys) is None
    # an unused point: the reference does not use it either, so nothing can cover for it
    P = np.vstack([pts, [[0.123, 0.456]]])
    assert selfcheck.check_flips(P, T, H, reference, hull_keys) is None


def test_check_flips_leaves_undecided_predicates_to_verify():
    """The C kernel's UNDECIDED (coordinates far apart in exponent) is neither a pass nor a failure."""
    from delcheck._repair import selfcheck

    K = engines.compiled_module("delcheck._core")
    pts = np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [0.5, -1e-300]])
    assert K.incircle(*pts[[0, 1, 2, 3]].reshape(-1)) == K.UNDECIDED
    T = np.array([[0, 1, 2], [1, 0, 3]], dtype=np.int64)  # sharing edge 0-1
    H = np.array([3, -1, -1, 0, -1, -1], dtype=np.int64)
    ref = (np.array([[1, 2, 0], [0, 3, 1]], dtype=np.int64), np.full(6, -1, np.int8))  # every row changed
    status, boundary, _ = K.check_flipped(
        pts, T.reshape(-1), H, ref[0].reshape(-1), ref[1], np.zeros(4, np.uint8), np.empty(2, np.uint8)
    )
    assert (status, boundary) == (K.CHECK_UNSURE, 4)
    keys = selfcheck.boundary_keys(T, H, 4)
    assert selfcheck.check_flips(pts, T, H, ref, keys) is None
    # the same edge between two unchanged rows with a reused sign: no predicate runs
    status, _, _ = K.check_flipped(
        pts, T.reshape(-1), H, T.reshape(-1), ref[1], np.zeros(4, np.uint8), np.empty(2, np.uint8)
    )
    assert status == K.CHECK_OK and selfcheck.check_flips(pts, T, H, (T, ref[1]), keys) is not None


# --------------------------------------------------------------------------
# the first pass in regions (Work.split_first_pass, the lawson_region kernel)


def _validated(pts, tris):
    from delcheck import _fastcheck
    from delcheck.validity import validate

    v = validate(pts, tris)
    assert v.mesh is not None and v.boundary_is_convex_hull
    signs = _fastcheck.incircle_halfedges_fast(pts, v.mesh.triangles, v.mesh.halfedges)
    return v.mesh.triangles.copy(), v.mesh.halfedges.copy(), signs


def _flips(pts, tris, H, signs, regions=None, limit=-1):
    from delcheck._repair.work import Work

    w = Work(pts, tris.copy(), H.copy(), len(tris), adopt=True)
    w.push_failing(signs)
    w.start_tracking()
    if regions is not None:
        w.split_first_pass(threaded=regions)
    done = w.lawson(limit=limit)
    w.lawson()
    return w, done


@pytest.mark.parametrize("case", ["random", "shuffled", "grid"])
def test_first_pass_in_regions_gives_the_serial_result(case):
    """Threaded or not, the regions give a Delaunay result; in general position, the serial loop's."""
    if case == "grid":
        pts, tris = meshgen.grid(20, 15, seed=4)
    else:
        pts, tris = meshgen.random_delaunay(1200, 9)
    bad = flipped(pts, tris, 200, 9)
    if case == "shuffled":  # triangles in no spatial order: most flips cross the parts
        bad = bad[np.random.default_rng(1).permutation(len(bad))]
    T0, H0, signs = _validated(pts, bad)
    serial, _ = _flips(pts, T0, H0, signs)
    seq, _ = _flips(pts, T0, H0, signs, regions=False)
    thr, _ = _flips(pts, T0, H0, signs, regions=True)
    out = [w.T[: 3 * w.m].reshape(-1, 3) for w in (serial, seq, thr)]
    assert np.array_equal(out[1], out[2]) and np.array_equal(seq.H, thr.H)  # the threads change nothing
    assert seq.flips == thr.flips
    for T in out:
        assert not oracle.non_delaunay_edges(pts, T), case
    if case != "grid":  # the same triangles as the serial loop (not necessarily in the same slots)
        assert tri_set(out[0]) == tri_set(out[1]) == tri_set(tris)
    # the statistics from what the parts recorded (removed input edges, made flags)
    with large_paths(speculate=True):
        r = repair(pts, bad)
    assert_stats(pts, bad, r)


def test_regions_are_independent():
    """Each part reads and writes only its own slots: running them in either order gives the same arrays."""
    from delcheck import _repair_kernels as rk
    from delcheck._repair.work import Work

    pts, tris = meshgen.random_delaunay(2000, 5)
    bad = flipped(pts, tris, 300, 5)
    T0, H0, signs = _validated(pts, bad)
    m = len(T0)
    results = []
    for order in ([0, 1], [1, 0]):
        w = Work(pts, T0.copy(), H0.copy(), m, adopt=True)
        deferred = np.full(3 * m, -1, dtype=np.int64)
        outs = []
        for k in order:
            lo, hi = m * k // 2, m * (k + 1) // 2
            out = np.zeros(4, dtype=np.int64)
            rk.lawson_region(
                w.T,
                w.H,
                w.fixed,
                w.made,
                w.xy,
                w.stack,
                w.instack,
                signs,
                np.empty(3 * m, np.int64),
                deferred,
                lo,
                hi,
                0,
                -1,
                out,
            )
            outs.append((k, out.copy()))
        results.append(
            (w.T.copy(), w.H.copy(), w.instack.copy(), deferred.copy(), sorted((k, o.tolist()) for k, o in outs))
        )
    a, b = results
    assert all(np.array_equal(x, y) for x, y in zip(a[:4], b[:4])) and a[4] == b[4]
    flips = sum(o[1][0] for o in a[4])
    deferred_count = sum(o[1][1] - 3 * (m * o[0] // 2) for o in a[4])
    assert flips > 0 and deferred_count > 0  # both happened: flips inside the parts, and edges across them
    # every deferred edge is marked 2, nothing is left marked 1
    d = a[3][a[3] >= 0]
    assert (a[2][d] == 2).all() and not (a[2] == 1).any()


def test_regions_respect_the_flip_limit():
    """A part over its share of the limit stops and hands back its stack; the flips can go on after."""
    pts = meshgen.random_points(3000, 8)
    sweep = meshgen.sweep_triangulation(pts)
    T0, H0, signs = _validated(pts, sweep)
    w, done = _flips(pts, T0, H0, signs, regions=False, limit=100)
    assert not done and w.flips > 0  # stopped (then finished by the second lawson() call)
    assert tri_set(w.T[: 3 * w.m].reshape(-1, 3)) == tri_set(meshgen.scipy_delaunay(pts))
