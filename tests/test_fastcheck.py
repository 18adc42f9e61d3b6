"""The compiled check kernels give exactly what the numpy reference paths give."""

import engines
import meshgen
import numpy as np
import pytest

import delcheck.engine as dispatch
from delcheck import verify
from delcheck.mesh import pair_halfedges
from delcheck.validity import convex_hull

fast = engines.compiled_module("delcheck._fastcheck")


def test_the_compiled_engine_is_there(monkeypatch):
    """The dispatch finds the compiled kernels (it falls back to numpy silently, so this test does not)."""
    monkeypatch.delenv("DELCHECK_ENGINE", raising=False)
    assert dispatch.engine() == "compiled"
    assert dispatch.fast_kernels(dispatch.COMPILED_MIN_TRIANGLES) is fast
    monkeypatch.setenv("DELCHECK_ENGINE", "numpy")
    assert dispatch.fast_kernels(10**6) is None and dispatch.engine() == "numpy"
    monkeypatch.delenv("DELCHECK_ENGINE")
    from delcheck import _core, predicates

    # Nearly collinear rows the float filter cannot decide, enough of them for the extension's share.
    rows = [np.full((dispatch.COMPILED_EXACT_MIN_ROWS, 2), v) for v in (0.1, 0.2, 0.3)]
    calls = []
    real = _core.orient2d_rows
    monkeypatch.setattr(_core, "orient2d_rows", lambda *a: calls.append(len(a[0])) or real(*a))
    predicates.orient2d(*rows)
    assert calls == [dispatch.COMPILED_EXACT_MIN_ROWS]


def both_paths(monkeypatch, fn):
    monkeypatch.setattr(dispatch, "COMPILED_MIN_TRIANGLES", 10**12)
    reference = fn()
    monkeypatch.setattr(dispatch, "COMPILED_MIN_TRIANGLES", 0)
    compiled = fn()
    return reference, compiled


def cases():
    pts, tris = meshgen.random_delaunay(300, seed=4)
    yield "random", pts, tris
    yield "flipped", pts, meshgen.perturbed(pts, tris, 40, seed=4)
    gpts, gtris = meshgen.grid(20, 20, 0.1, seed=1)
    yield "grid i/10", gpts, gtris
    yield "tiny scale", pts * 2.0**-1000, tris
    yield "plain range, low end", (pts + 1) * 2.0**-197, tris  # the kernels' unguarded filters
    yield "plain range, high end", (pts + 1) * 2.0**247, tris
    grid_pts, grid_tris = meshgen.grid(20, 20, 0.1, seed=1)
    yield "grid at the plain range's low end", (grid_pts + 1) * 2.0**-197, grid_tris
    yield "huge scale", pts * 2.0**900, tris
    holed = tris[np.random.default_rng(0).random(len(tris)) > 0.1]
    yield "holes", pts, holed
    yield "fold", pts, np.vstack([tris, tris[:1]])
    yield (
        "non-manifold",
        pts,
        np.vstack([tris, [[tris[0, 0], tris[0, 1], int(np.setdiff1d(np.arange(300), tris[0])[0])]]]),
    )
    reversed_ = tris.copy()
    reversed_[::3] = reversed_[::3, ::-1]
    yield "reoriented", pts, reversed_


@pytest.mark.parametrize("name,pts,tris", list(cases()), ids=[c[0] for c in cases()])
def test_verify_is_identical_on_both_paths(monkeypatch, name, pts, tris):
    reference, compiled = both_paths(monkeypatch, lambda: verify(pts, tris).to_dict())
    reference.pop("seconds"), compiled.pop("seconds")
    assert compiled == reference


def test_pairing_matches_numpy_and_declines_bad_meshes():
    pts, tris = meshgen.random_delaunay(500, seed=9)
    assert np.array_equal(fast.pair_halfedges_fast(tris, 500), pair_halfedges(tris, 500).halfedges)
    assert fast.pair_halfedges_fast(np.vstack([tris, tris[:1]]), 500) is None


def test_hull_matches_on_both_paths(monkeypatch):
    pts = np.random.default_rng(2).normal(size=(5000, 2))
    reference, compiled = both_paths(monkeypatch, lambda: convex_hull(pts).tolist())
    assert compiled == reference


def _fan(k):
    """A vertex of degree k: a regular k-gon around the origin."""
    angles = np.arange(k) * (2 * np.pi / k)
    pts = np.vstack([[0.0, 0.0], np.column_stack([np.cos(angles), np.sin(angles)])])
    tris = np.array([[0, 1 + i, 1 + (i + 1) % k] for i in range(k)])
    return pts, tris


def split_cases():
    yield from ((name, pts, tris) for name, pts, tris in cases())
    pts, tris = meshgen.random_delaunay(2000, seed=11)
    shuffled = np.random.default_rng(5).permutation(len(tris))
    yield "shuffled", pts, tris[shuffled]
    yield "unused vertices", np.vstack([pts, [[5.0, 5.0], [6.0, 6.0]]]), tris
    yield "busy vertex", *_fan(300)
    yield "tiny", np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]]), np.array([[0, 1, 2]])


@pytest.mark.parametrize("name,pts,tris", list(split_cases()), ids=[c[0] for c in split_cases()])
def test_threaded_steps_give_the_arrays_of_one_thread(name, pts, tris):
    """Every split of the compiled steps over threads gives the same arrays, bit for bit."""
    pts = np.ascontiguousarray(pts, dtype=np.float64)
    tris = np.ascontiguousarray(tris, dtype=np.int64)
    results = {parts: fast.check_arrays(pts, tris, parts=parts) for parts in (1, 2, 3)}
    for parts in (2, 3):
        for one, many in zip(results[1], results[parts]):
            assert (one is None) == (many is None)
            if one is not None:
                assert one.dtype == many.dtype and np.array_equal(one, many)
    twins = {parts: fast.pair_halfedges_fast(tris, len(pts), parts=parts) for parts in (1, 2, 3)}
    reference = pair_halfedges(tris, len(pts))
    if name == "busy vertex":  # degree 300: left to the numpy path
        assert all(t is None for t in twins.values())
    elif len(reference.non_manifold) or len(reference.same_side):
        assert all(t is None for t in twins.values())
    else:
        assert all(np.array_equal(t, reference.halfedges) for t in twins.values())
        signs = [fast.incircle_halfedges_fast(pts, tris, reference.halfedges, parts=p) for p in (1, 2, 3)]
        assert all(np.array_equal(s, signs[0]) for s in signs)
        if results[1][1] is not None:
            assert np.array_equal(results[1][1], reference.halfedges) and np.array_equal(results[1][2], signs[0])
    orientation = [fast.orient_triangles_fast(pts, tris)] + [r[0] for r in results.values()]
    assert all(np.array_equal(o, orientation[0]) for o in orientation)


def test_the_validation_splits_by_the_engines_thread_policy(monkeypatch):
    """The kernels run in one thread unless told; validate passes engine.threads (DELCHECK_THREADS here)."""
    from delcheck.validity import validate

    pts, tris = meshgen.random_delaunay(300, 4)
    seen = []
    real = fast.check_arrays
    monkeypatch.setattr(fast, "check_arrays", lambda *a, **k: seen.append(k["parts"]) or real(*a, **k))
    for setting, expected in (("3", 3), ("0", 1), (None, 1)):  # 300 points: below THREADS_MIN_TRIANGLES
        if setting is None:
            monkeypatch.delenv("DELCHECK_THREADS", raising=False)
        else:
            monkeypatch.setenv("DELCHECK_THREADS", setting)
        validate(pts, tris)
        assert seen.pop() == expected == dispatch.threads(len(tris))


def test_plain_range_bounds():
    from delcheck._fastcheck import plain_range

    inside = np.array([[0.0, 2.0**-197], [-(2.0**248), -0.0]])
    assert plain_range(inside)
    for bad in (2.0**-198, 2.0**248 * (1 + 2.0**-52), np.inf, np.nan, 5e-324):
        assert not plain_range(np.array([[1.0, 1.0], [bad, 1.0]]))


def test_pairing_declines_beyond_its_packed_words(monkeypatch):
    """Vertex and half-edge ids beyond what a bucket word packs go to the numpy path (None), not overflow."""
    pts = np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [1.0, 1.0]])
    tris = np.array([[0, 1, 2], [1, 3, 2]], dtype=np.int64)
    assert fast.pair_halfedges_fast(tris, 4) is not None
    monkeypatch.setattr(fast, "_MAX_PACKED_VERTEX", 3)
    assert fast.pair_halfedges_fast(tris, 4) is None and fast.check_arrays(pts, tris)[1] is None
    monkeypatch.undo()
    monkeypatch.setattr(fast, "_MAX_PACKED_HALFEDGE", 5)
    assert fast.pair_halfedges_fast(tris, 4) is None
