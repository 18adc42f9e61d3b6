"""The validation's shortcuts give the verdicts and arrays of the full tests.

When every point is used, a boundary that is one convex loop winding once is
taken to be the convex hull without computing the hull. Each case here is
also run with that shortcut disabled (``all_used`` forced False), and the two
results must agree.
"""

import engines
import meshgen
import numpy as np
import pytest

import delcheck.engine as dispatch
import delcheck.validity as validity
from delcheck.errors import UsageError
from delcheck.validity import validate

SQUARE = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])
SQUARE_TRIS = np.array([[0, 1, 2], [0, 2, 3]])


def summary(v, signs=True):
    return (
        v.valid,
        v.boundary_is_convex_hull,
        [f.to_dict() for f in v.findings],
        v.duplicates.tolist(),
        v.unused_points.tolist(),
        None if v.vertex_map is None else v.vertex_map.tolist(),
        None if v.mesh is None else v.mesh.triangles.tolist(),
        None if v.mesh is None else v.mesh.halfedges.tolist(),
        None if v.halfedge_signs is None or not signs else v.halfedge_signs.tolist(),
    )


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
    collinear = np.array([[0.0, 0.0], [1.0, 0.0], [2.0, 0.0], [2.0, 2.0], [0.0, 2.0]])
    yield "all used, collinear points on hull edges", collinear, np.array([[0, 1, 4], [1, 3, 4], [1, 2, 3]]), {}, True
    yield "unused point outside a convex boundary", np.vstack([SQUARE, [[2.0, 0.5]]]), SQUARE_TRIS, {}, False
    yield "unused point inside", np.vstack([SQUARE, [[0.5, 0.25]]]), SQUARE_TRIS, {}, True
    yield "unused point on a boundary edge", np.vstack([SQUARE, [[1.0, 0.5]]]), SQUARE_TRIS, {}, True
    yield "unused point on the hull's extension", np.vstack([SQUARE, [[2.0, 0.0]]]), SQUARE_TRIS, {}, False
    # Merged duplicates: point_ids is a subset of the points.
    dup = np.vstack([SQUARE, SQUARE[[2, 0]]])
    yield "merged duplicates of corners", dup, np.array([[0, 1, 4], [5, 2, 3]]), {"merge_duplicates": True}, True
    yield (
        "merged, unused duplicates outside",
        np.vstack([SQUARE, [[2.0, 0.5], [2.0, 0.5]]]),
        SQUARE_TRIS,
        {"merge_duplicates": True},
        False,
    )
    out = np.vstack([SQUARE, [[0.5, 0.5], [0.5, 0.5]]])
    yield (
        "merged, duplicates inside, one used",
        out,
        np.array([[0, 1, 5], [1, 2, 5], [2, 3, 5], [3, 0, 5]]),
        {"merge_duplicates": True},
        True,
    )
    yield (
        "pinched",
        np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [-1.0, 0.0], [0.0, -1.0]]),
        np.array([[0, 1, 2], [0, 3, 4]]),
        {},
        False,
    )
    yield "holes", pts, tris[np.random.default_rng(0).random(len(tris)) > 0.1], {}, None
    ring, rtris = meshgen.ring_delaunay(40, seed=1, with_center=False)
    yield "ring", ring, rtris, {}, None
    yield "grid (collinear hull points)", *meshgen.grid(12, 9, 0.1, seed=2), {}, True
    yield "flipped", pts, meshgen.perturbed(pts, tris, 30, seed=3), {}, True
    jpts, jtris = meshgen.jittered_grid(10, 10, 0.2, seed=4)
    yield "jittered grid, one triangle removed", jpts, jtris[1:], {}, None
    yield "jittered grid, a corner point unused", np.vstack([jpts, jpts.min(axis=0) - 1]), jtris, {}, False


@pytest.mark.parametrize("fast", [False, True], ids=["numpy", "compiled"])
@pytest.mark.parametrize("name,pts,tris,kw,hull", list(cases()), ids=[c[0] for c in cases()])
def test_shortcut_agrees_with_the_hull_test(monkeypatch, fast, name, pts, tris, kw, hull):
    monkeypatch.setattr(dispatch, "COMPILED_MIN_TRIANGLES", 0 if fast else 10**12)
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


def bad_inputs():
    pts, tris = meshgen.random_delaunay(300, seed=7)
    yield "valid", pts, tris, {}
    yield "valid, no copy", pts, tris, {"copy": False}
    p = pts.copy()
    p[[5, 9], [1, 0]] = [np.nan, np.inf]
    yield "nonfinite", p, tris, {}
    t = tris.copy()
    t[[3, 8], [2, 0]] = [300, -1]
    yield "out of range", pts, t, {}
    yield "nonfinite and out of range", p, t, {}
    t = tris.copy()
    t[[4, 11]] = [[1, 2, 1], [7, 7, 7]]
    yield "repeated", pts, t, {}
    yield "repeated and merging", pts, t, {"merge_duplicates": True}
    # Duplicates merged into a repeated vertex: only the remapped triangles repeat it.
    d = np.vstack([pts, pts[tris[0, :1]]])
    t = tris.copy()
    t[0, 1] = 300
    yield "repeated after merging", d, t, {"merge_duplicates": True}
    yield "duplicates not merged", d, t, {}
    d = np.vstack([pts, pts[tris[:, 0][:5]]])
    t = tris.copy()
    t[:5, 0] = 300 + np.arange(5)
    yield "merged duplicates", d, t, {"merge_duplicates": True}
    q = int(tris[0, 0])
    yield (
        "merged, a vertex used only through its duplicate",
        np.vstack([pts, pts[[q]]]),
        np.where(tris == q, 300, tris),
        {"merge_duplicates": True},
    )
    yield "unused points", np.vstack([pts, [[0.5, 0.5], [3.0, 3.0]]]), tris, {}
    yield "unused merged", np.vstack([pts, [[3.0, 3.0], [3.0, 3.0]]]), tris, {"merge_duplicates": True}
    yield "unused copies, not merged", np.vstack([pts, pts[tris[:4, 1]], [[3.0, 3.0], [3.0, 3.0]]]), tris, {}
    yield "copies used instead of the first", np.vstack([pts, pts[[q]]]), np.where(tris == q, 300, tris), {}
    r = tris.copy()
    r[::3] = r[::3, ::-1]
    yield "reoriented", pts, r, {}
    yield "reoriented, no copy", pts, r, {"copy": False}
    every_third = np.arange(len(t))[:, None] % 3 == 0
    yield "reoriented, merged", d, np.where(every_third, t[:, ::-1], t), {"merge_duplicates": True}
    yield "int32", pts, r.astype(np.int32), {}
    yield "int32, no copy", pts, r.astype(np.int32), {"copy": False}
    yield "not contiguous", pts, np.asfortranarray(r), {}
    yield "big-endian", pts, r.astype(">i8"), {}
    yield "flat", pts, r.reshape(-1), {}
    yield "fold", pts, np.vstack([tris, tris[:1]]), {}
    # An edge used twice in the same direction: the two triangles on one side of it.
    yield (
        "same-side fold",
        np.array([[0.0, 0.0], [2.0, 0.0], [1.0, 1.0], [1.0, 2.0]]),
        np.array([[0, 1, 2], [0, 1, 3]]),
        {},
    )


@pytest.mark.parametrize("name,pts,tris,kw", list(bad_inputs()), ids=[c[0] for c in bad_inputs()])
def test_scan_gives_the_numpy_findings(monkeypatch, name, pts, tris, kw):
    def run():
        before = tris.copy()
        v = validate(pts, tris, **kw)  # every input here gets a Validation (findings), never an exception
        assert np.array_equal(tris, before) and tris.dtype == before.dtype  # never written into
        shares = v.mesh is not None and np.shares_memory(v.mesh.triangles, tris)
        return summary(v, signs=False), shares, None if v.mesh is None else v.mesh.triangles.dtype

    monkeypatch.setattr(dispatch, "COMPILED_MIN_TRIANGLES", 10**12)
    reference = run()
    monkeypatch.setattr(dispatch, "COMPILED_MIN_TRIANGLES", 0)
    assert run() == reference  # (the in-circle signs come from the compiled path only)
    # The mesh shares int64 triangles given with copy=False, unless it changed them.
    assert reference[1] == (name == "valid, no copy")


@pytest.mark.parametrize("fast", [False, True], ids=["numpy", "compiled"])
def test_points_with_a_third_column_are_refused(monkeypatch, fast):
    # Outside validate's contract ((n, 2) points): a UsageError (a ValueError) on either path, not a verdict.
    pts, tris = meshgen.random_delaunay(300, seed=7)
    monkeypatch.setattr(dispatch, "COMPILED_MIN_TRIANGLES", 0 if fast else 10**12)
    with pytest.raises(UsageError, match=r"shape \(n, 2\), not \(300, 3\)"):
        validate(np.column_stack([pts, np.zeros(300)]), tris)


def test_scan_arrays_flags():
    fast = engines.compiled_module("delcheck._fastcheck")
    pts = np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [np.nan, 1.0]])
    tris = np.array([[0, 1, 2], [0, 0, 1], [0, 1, 4]])
    out, flags, used = fast.scan_arrays(pts, tris)
    assert flags == fast.NONFINITE | fast.REPEATED | fast.OUT_OF_RANGE
    assert np.array_equal(out, tris) and not np.shares_memory(out, tris) and out.dtype == np.int64
    assert used.tolist() == [True, True, True, False]
    out, flags, used = fast.scan_arrays(pts[:3], tris[:1], copy=False)
    assert flags == fast.PLAIN and np.shares_memory(out, tris)


@pytest.mark.parametrize(
    "value", [0.0, -0.0, 1.0, 2.0**-197, -(2.0**248), 2.0**-198, 2.0**248 * (1 + 2.0**-52), 5e-324, np.inf, np.nan]
)
@pytest.mark.parametrize("column", [0, 1])
def test_scan_arrays_plain_flag_is_plain_range(value, column):
    # check_arrays takes the scan's flag for plain_range: unguarded filters on it.
    fast = engines.compiled_module("delcheck._fastcheck")
    from delcheck._fastcheck import plain_range

    pts = np.array([[1.0, 1.0], [0.5, 3.0], [2.0, 2.0]])
    pts[1, column] = value
    _, flags, _ = fast.scan_arrays(pts, np.array([[0, 1, 2]]))
    assert bool(flags & fast.PLAIN) == bool(plain_range(pts))
    assert bool(flags & fast.NONFINITE) == (not np.isfinite(value))
