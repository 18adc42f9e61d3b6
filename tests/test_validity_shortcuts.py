"""The validation's shortcuts give the verdicts and arrays of the full tests.

When every point is used, a boundary that is one convex loop winding once is
taken to be the convex hull without computing the hull. Each case here is
also run with that shortcut disabled (``all_used`` forced False), and the two
results must agree.
"""

import numpy as np
import pytest

import delcheck._dispatch as dispatch
import delcheck.validity as validity
from delcheck.validity import validate

import meshgen

SQUARE = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])
SQUARE_TRIS = np.array([[0, 1, 2], [0, 2, 3]])


def summary(v):
    return (v.valid, v.boundary_is_convex_hull, [f.to_dict() for f in v.findings],
            v.unused_points.tolist(), None if v.vertex_map is None else v.vertex_map.tolist(),
            None if v.mesh is None else v.mesh.triangles.tolist(),
            None if v.mesh is None else v.mesh.halfedges.tolist(),
            None if v.halfedge_signs is None else v.halfedge_signs.tolist())


def without_shortcut(monkeypatch, fn):
    full = validity._check_boundary
    monkeypatch.setattr(validity, "_check_boundary", lambda mesh, ids, all_used=False: full(mesh, ids))
    try:
        return fn()
    finally:
        monkeypatch.setattr(validity, "_check_boundary", full)


def l_shape():
    # A 3x3 grid of unit squares without its top-right square: concave.
    pts = np.array([[x, y] for y in range(4) for x in range(4)], dtype=float)
    tris = []
    for j in range(3):
        for i in range(3):
            if (i, j) != (2, 2):
                a = 4 * j + i
                tris += [[a, a + 1, a + 5], [a, a + 5, a + 4]]
    return pts[:15], np.array(tris)


def cases():
    pts, tris = meshgen.random_delaunay(200, seed=3)
    yield "random", pts, tris, {}, True
    yield "all used, concave", *l_shape(), {}, False
    yield "all used, collinear points on hull edges", np.array(
        [[0.0, 0.0], [1.0, 0.0], [2.0, 0.0], [2.0, 2.0], [0.0, 2.0]]), np.array([[0, 1, 4], [1, 3, 4], [1, 2, 3]]), {}, True
    yield "unused point outside a convex boundary", np.vstack([SQUARE, [[2.0, 0.5]]]), SQUARE_TRIS, {}, False
    yield "unused point inside", np.vstack([SQUARE, [[0.5, 0.25]]]), SQUARE_TRIS, {}, True
    yield "unused point on a boundary edge", np.vstack([SQUARE, [[1.0, 0.5]]]), SQUARE_TRIS, {}, True
    yield "unused point on the hull's extension", np.vstack([SQUARE, [[2.0, 0.0]]]), SQUARE_TRIS, {}, False
    # Merged duplicates: point_ids is a subset of the points.
    dup = np.vstack([SQUARE, SQUARE[[2, 0]]])
    yield "merged duplicates of corners", dup, np.array([[0, 1, 4], [5, 2, 3]]), {"merge_duplicates": True}, True
    yield "merged, unused duplicates outside", np.vstack([SQUARE, [[2.0, 0.5], [2.0, 0.5]]]), \
        SQUARE_TRIS, {"merge_duplicates": True}, False
    out = np.vstack([SQUARE, [[0.5, 0.5], [0.5, 0.5]]])
    yield "merged, duplicates inside, one used", out, np.array([[0, 1, 5], [1, 2, 5], [2, 3, 5], [3, 0, 5]]), \
        {"merge_duplicates": True}, True
    yield "pinched", np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [-1.0, 0.0], [0.0, -1.0]]), \
        np.array([[0, 1, 2], [0, 3, 4]]), {}, False
    yield "holes", pts, tris[np.random.default_rng(0).random(len(tris)) > 0.1], {}, None
    ring, rtris = meshgen.ring_delaunay(40, seed=1, with_center=False)
    yield "ring", ring, rtris, {}, None


@pytest.mark.parametrize("fast", [False, True], ids=["numpy", "compiled"])
@pytest.mark.parametrize("name,pts,tris,kw,hull", list(cases()), ids=[c[0] for c in cases()])
def test_shortcut_agrees_with_the_hull_test(monkeypatch, fast, name, pts, tris, kw, hull):
    monkeypatch.setattr(dispatch, "FAST_MIN_TRIANGLES", 0 if fast else 10**12)
    v = validate(pts, tris, **kw)
    assert summary(v) == summary(without_shortcut(monkeypatch, lambda: validate(pts, tris, **kw)))
    if hull is not None:
        assert v.valid and v.boundary_is_convex_hull == hull


def test_no_hull_when_every_point_is_used(monkeypatch):
    # The shortcut is taken: the hull is not computed at all.
    pts, tris = meshgen.random_delaunay(200, seed=5)
    monkeypatch.setattr(validity, "convex_hull", lambda *a: pytest.fail("hull computed"))
    v = validate(pts, tris)
    assert v.valid and v.boundary_is_convex_hull
