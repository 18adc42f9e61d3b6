"""The compiled check kernels give exactly what the numpy reference paths give."""

import numpy as np
import pytest

import delcheck._dispatch as dispatch
from delcheck import verify
from delcheck.mesh import pair_halfedges
from delcheck.validity import convex_hull

import meshgen

fast = pytest.importorskip("delcheck._fastcheck")


def both_paths(monkeypatch, fn):
    monkeypatch.setattr(dispatch, "FAST_MIN_TRIANGLES", 10**12)
    reference = fn()
    monkeypatch.setattr(dispatch, "FAST_MIN_TRIANGLES", 0)
    compiled = fn()
    return reference, compiled


def cases():
    pts, tris = meshgen.random_delaunay(300, seed=4)
    yield "random", pts, tris
    yield "flipped", pts, meshgen.perturbed(pts, tris, 40, seed=4)
    gpts, gtris = meshgen.grid(20, 20, 0.1, seed=1)
    yield "grid i/10", gpts, gtris
    yield "tiny scale", pts * 2.0**-1000, tris
    yield "huge scale", pts * 2.0**900, tris
    holed = tris[np.random.default_rng(0).random(len(tris)) > 0.1]
    yield "holes", pts, holed
    yield "fold", pts, np.vstack([tris, tris[:1]])
    yield "non-manifold", pts, np.vstack([tris, [[tris[0, 0], tris[0, 1], int(np.setdiff1d(np.arange(300), tris[0])[0])]]])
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
