"""Repair's C kernels (:mod:`delcheck._core`) against their Python twins (:mod:`delcheck._repair_kernels`).

Each kernel runs on the same inputs in both modules and every array it
writes (and what it returns) must be equal, element for element: flipped
random meshes, sweep triangulations (many flips, the flip limit), cocircular
grids (in-circle signs 0). Where the C kernels cannot decide a predicate
(coordinates spanning extreme exponent ranges: they hand the edge to the
caller) the Python ones, exact throughout, decide it: there the results are
judged by the Fraction oracle instead, and the final triangulations compared.
The results of whole repairs on both engines are compared here too; the
Fraction oracle judges them in tests/test_repair.py.
"""

from __future__ import annotations

import meshgen
import numpy as np
import oracle
import pytest

C = pytest.importorskip("delcheck._core")
from delcheck import _repair_kernels as PY  # noqa: E402 - after the extension check

MODULES = (C, PY)

CONSTANTS = (
    "SP",
    "FLIPS",
    "NREMOVED",
    "SEED",
    "M3",
    "LIMIT",
    "SP0",
    "STATUS",
    "LOWWATER",
    "PROBE",
    "TRACK",
    "CTL_SIZE",
    "SEED_NONE",
    "SEED_ALL",
    "SEED_SIGNS",
    "DONE",
    "OVER_LIMIT",
    "CHECK_OK",
    "CHECK_WRONG",
    "CHECK_UNSURE",
)


def test_constants_are_the_python_kernels():
    assert {k: getattr(C, k) for k in CONSTANTS} == {k: getattr(PY, k) for k in CONSTANTS}


def _extreme(seed):
    """A 1e-100 cluster with three 1e100 points: the kernels leave in-circle tests undecided."""
    rng = np.random.default_rng(seed)
    p = np.vstack([rng.uniform(-1, 1, (40, 2)) * 1e-100, [[1e100, 0], [-1e100, 1e100], [0, -1e100]]])
    return p, meshgen.sweep_triangulation(p)


def _case(name, seed):
    if name == "random":
        pts, tris = meshgen.random_delaunay(600, seed)
        return pts, meshgen.perturbed(pts, tris, 100, seed)
    if name == "sweep":
        pts = meshgen.random_points(500, seed)
        return pts, meshgen.sweep_triangulation(pts)
    if name == "grid":
        pts, tris = meshgen.grid(16, 12, seed=seed)
        return pts, meshgen.perturbed(pts, tris, 60, seed)
    if name == "shuffled":
        pts, tris = meshgen.random_delaunay(600, seed)
        bad = meshgen.perturbed(pts, tris, 100, seed)
        return pts, bad[np.random.default_rng(seed).permutation(len(bad))]
    return _extreme(seed)


CASES = [(name, seed) for name in ("random", "sweep", "grid", "shuffled") for seed in (0, 1)]
EXTREME = [("extreme", 0), ("extreme", 1)]  # C leaves in-circle tests undecided there, Python does not


def _validated(pts, tris):
    from delcheck import _fastcheck
    from delcheck.validity import validate

    v = validate(pts, tris)
    assert v.mesh is not None and v.boundary_is_convex_hull
    signs = _fastcheck.incircle_halfedges_fast(pts, v.mesh.triangles, v.mesh.halfedges)
    return (
        np.ascontiguousarray(pts, dtype=np.float64),
        v.mesh.triangles.copy(),
        v.mesh.halfedges.copy(),
        np.ascontiguousarray(signs, dtype=np.int8),
    )


class _State:
    """The working arrays of a flips-only repair (as delcheck._repair.work.Work holds them)."""

    def __init__(self, K, xy, tris, H, signs, fixed=None):
        m = len(tris)
        self.K, self.xy, self.m = K, xy, m
        self.T = tris.reshape(-1).copy()
        self.H = H.copy()
        self.fixed = np.zeros(3 * m, np.uint8) if fixed is None else fixed.copy()
        self.made = np.zeros(3 * m, np.uint8)
        self.stack = np.zeros(3 * m, np.int64)
        self.instack = np.zeros(3 * m, np.uint8)
        self.ctl = np.zeros(K.CTL_SIZE, np.int64)
        self.ctl[K.LIMIT] = -1
        self.ctl[K.TRACK] = 1
        self.signs = signs
        self.removed = np.zeros(2 * m + 16, np.int64)
        self.pend_e = np.zeros(7, np.int64)  # small: the loop returns often with pending edges
        self.pend_quad = np.zeros((7, 4), np.int64)
        self.res = (np.zeros(0, np.int64), np.zeros((0, 4), np.int64), np.zeros(0, np.int8))

    def arrays(self):
        return dict(
            T=self.T,
            H=self.H,
            fixed=self.fixed,
            made=self.made,
            stack=self.stack,
            instack=self.instack,
            ctl=self.ctl,
            removed=self.removed[: self.ctl[self.K.NREMOVED]],
            pend_e=self.pend_e,
            pend_quad=self.pend_quad,
        )

    def lawson(self, limit=-1, log=None):
        """:meth:`delcheck._repair.work.Work.lawson`'s loop, pending edges decided by the Python predicates."""
        from delcheck.predicates import incircle

        K, ctl = self.K, self.ctl
        ctl[K.LIMIT] = limit
        res = self.res  # (decided after the previous call stopped: kept for the next, as _Work does)
        while True:
            ctl[K.M3] = 3 * self.m
            npend = int(
                K.lawson(
                    self.T,
                    self.H,
                    self.fixed,
                    self.made,
                    self.xy,
                    self.stack,
                    self.instack,
                    ctl,
                    self.signs,
                    self.removed,
                    *res,
                    self.pend_e,
                    self.pend_quad,
                )
            )
            if log is not None:
                log.append((npend, ctl.copy(), self.pend_e[:npend].copy(), self.pend_quad[:npend].copy()))
            if npend:
                q = self.pend_quad[:npend].copy()
                P = self.xy
                res = (
                    self.pend_e[:npend].copy(),
                    q,
                    incircle(P[q[:, 2]], P[q[:, 0]], P[q[:, 1]], P[q[:, 3]]).astype(np.int8),
                )
            else:
                res = (np.zeros(0, np.int64), np.zeros((0, 4), np.int64), np.zeros(0, np.int8))
            if ctl[K.STATUS] == K.OVER_LIMIT or (npend == 0 and ctl[K.SP] == 0):
                self.res = res
                return ctl[K.STATUS] != K.OVER_LIMIT


def _assert_same(a: dict, b: dict, what=""):
    assert a.keys() == b.keys()
    for k in a:
        x, y = np.asarray(a[k]), np.asarray(b[k])
        assert x.dtype == y.dtype and x.shape == y.shape and np.array_equal(x, y), (what, k)


@pytest.mark.parametrize("name,seed", CASES)
@pytest.mark.parametrize("seed_mode", ["signs", "all"])
def test_lawson_writes_what_c_writes(name, seed, seed_mode):
    xy, tris, H, signs = _validated(*_case(name, seed))
    states, logs = [], []
    for K in MODULES:
        s = _State(K, xy, tris, H, signs)
        s.ctl[K.SEED] = K.SEED_SIGNS if seed_mode == "signs" else K.SEED_ALL
        log = []
        done = s.lawson(limit=len(tris) // 50, log=log)  # over the limit on the sweeps
        if not done:
            s.lawson(log=log)
        states.append(s)
        logs.append((done, log))
    _assert_same(states[0].arrays(), states[1].arrays(), name)
    assert logs[0][0] == logs[1][0] and len(logs[0][1]) == len(logs[1][1])
    for x, y in zip(logs[0][1], logs[1][1]):
        assert x[0] == y[0] and all(np.array_equal(u, v) for u, v in zip(x[1:], y[1:]))
    out = states[0].T.reshape(-1, 3)
    assert not oracle.non_delaunay_edges(xy, out)
    if name == "sweep":
        assert not logs[0][0]  # the limit was met


@pytest.mark.parametrize("name,seed", EXTREME)
def test_lawson_decides_what_c_hands_to_the_caller(name, seed):
    """C pends in-circle tests it cannot decide; the Python loop decides them: the same Delaunay triangulation."""
    xy, tris, H, signs = _validated(*_case(name, seed))
    results = []
    for K in MODULES:
        s = _State(K, xy, tris, H, signs)
        s.ctl[K.SEED] = K.SEED_SIGNS
        log = []
        assert s.lawson(log=log)
        results.append((s, log))
    assert any(entry[0] for entry in results[0][1])  # C took the pending path
    assert not any(entry[0] for entry in results[1][1]) and len(results[1][1]) == 1  # Python never does
    for s, _ in results:
        assert not oracle.non_delaunay_edges(xy, s.T.reshape(-1, 3))
    rows = [{tuple(sorted(t)) for t in s.T.reshape(-1, 3).tolist()} for s, _ in results]
    assert rows[0] == rows[1]  # (no four points cocircular: one Delaunay triangulation)


@pytest.mark.parametrize("name,seed", CASES)
@pytest.mark.parametrize("limit", [-1, 20])
def test_regions_and_their_seeding_write_what_c_writes(name, seed, limit):
    xy, tris, H, signs = _validated(*_case(name, seed))
    m = len(tris)
    fixed = np.zeros(3 * m, np.uint8)
    fixed[np.random.default_rng(seed).choice(3 * m, 3 * m // 20, replace=False)] = 1  # some edges never flipped
    fixed[H[fixed == 1][H[fixed == 1] >= 0]] = 1
    results = []
    for K in MODULES:
        s = _State(K, xy, tris, H, signs, fixed)
        cuts = [0, m // 3, m]
        deferred = np.full(3 * m, -1, np.int64)
        outs, removed = [], []
        for k in (1, 0):  # in either order: the parts are independent
            out = np.zeros(4, np.int64)
            rem = np.full(3 * (cuts[k + 1] - cuts[k]) + 16, -1, np.int64)
            K.lawson_region(
                s.T,
                s.H,
                s.fixed,
                s.made,
                s.xy,
                s.stack,
                s.instack,
                signs,
                rem,
                deferred,
                cuts[k],
                cuts[k + 1],
                1,
                limit,
                out,
            )
            outs.append(out)
            removed.append(rem)
        K.seed_deferred(
            s.stack,
            s.instack,
            s.ctl,
            deferred,
            np.array([[3 * cuts[k], outs[1 - k][1]] for k in range(2)], dtype=np.int64),
        )
        got = s.arrays()
        got.update(deferred=deferred, outs=np.array(outs), removed_parts=np.concatenate(removed))
        s.lawson()
        got.update({f"after_{k}": v for k, v in s.arrays().items()})
        results.append(got)
    _assert_same(results[0], results[1], name)
    assert results[0]["outs"][:, 0].sum() > 0  # the parts flipped


@pytest.mark.parametrize("name,seed", CASES)
def test_statistics_and_self_check_are_c_s(name, seed):
    xy, tris, H, signs = _validated(*_case(name, seed))
    m, n = len(tris), len(xy)
    outs = []
    for K in MODULES:
        s = _State(K, xy, tris, H, signs)
        s.ctl[K.SEED] = K.SEED_SIGNS
        s.lawson()
        got = {"flags": K.edge_flags(H, signs)}
        inp = np.full(3 * m, 7, np.uint8)
        src = np.full(m, -9, np.int64)
        got["changed"] = np.int64(
            K.flip_stats(s.T, s.H, s.made, m, tris, s.removed, s.ctl[K.NREMOVED], np.int64(n), inp, src)
        )
        got.update(inp=inp, src=src)
        for label, (T, HH) in {
            "result": (s.T, s.H),
            "input": (tris.reshape(-1), H),
            "broken_twin": (s.T, np.where(np.arange(3 * m) == 5, 4, s.H)),
            "bad_vertex": (np.where(np.arange(3 * m) == 1, n, s.T), s.H),
            "unflipped_edge": (s.T.copy(), s.H),
        }.items():
            if label == "unflipped_edge":  # the input's rows with the result's twins: wrong somewhere
                T = tris.reshape(-1).copy()
            used = np.zeros(n, np.uint8)
            changed = np.full(m, 9, np.uint8)
            got[label] = np.array(K.check_flipped(xy, T, HH, tris.reshape(-1), signs, used, changed))
            got[label + "_used"], got[label + "_changed"] = used, changed
        outs.append(got)
    _assert_same(outs[0], outs[1], name)
    assert outs[0]["result"][0] in (C.CHECK_OK, C.CHECK_UNSURE) and outs[0]["broken_twin"][0] == C.CHECK_WRONG
    # flip_stats against brute force: the source triangle of each row, the edges not in the input
    rows = outs[0]
    by_set = {}
    for i, t in enumerate(tris.tolist()):
        by_set.setdefault(tuple(sorted(t)), i)
    T = _State(C, xy, tris, H, signs)
    T.ctl[C.SEED] = C.SEED_SIGNS
    T.lawson()
    result = T.T.reshape(-1, 3)
    assert rows["src"].tolist() == [by_set.get(tuple(sorted(t)), -1) for t in result.tolist()]

    def edges(tt):
        return {(min(u, v), max(u, v)) for a, b, c in tt.tolist() for u, v in ((a, b), (b, c), (c, a))}

    assert int(rows["changed"]) == len(edges(result) - edges(tris))


def test_check_flipped_is_unsure_in_c_where_a_predicate_is_undecided_and_decides_in_python():
    """UNDECIDED is neither a pass nor a failure in C (tests/test_repair.py has the same case); Python decides."""
    pts = np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [0.5, -1e-300]])
    T = np.array([0, 1, 2, 1, 0, 3], dtype=np.int64)
    H = np.array([3, -1, -1, 0, -1, -1], dtype=np.int64)
    ref = np.array([1, 2, 0, 0, 3, 1], dtype=np.int64)
    got = [
        tuple(K.check_flipped(pts, T, H, ref, np.full(6, -1, np.int8), np.zeros(4, np.uint8), np.empty(2, np.uint8)))
        for K in MODULES
    ]
    assert got[0] == (C.CHECK_UNSURE, 4, 0)
    assert oracle.non_delaunay_edges(pts, T.reshape(-1, 3))  # (0.5, -1e-300) is inside the circle of 0, 1, 2
    assert got[1] == (PY.CHECK_WRONG, 0, 0)


def test_bad_arguments_raise_instead_of_reading_out_of_bounds():
    xy, tris, H, signs = _validated(*_case("random", 0))
    s = _State(C, xy, tris, H, signs)
    with pytest.raises(TypeError):
        C.lawson(
            s.T.astype(np.int32),
            s.H,
            s.fixed,
            s.made,
            xy,
            s.stack,
            s.instack,
            s.ctl,
            signs,
            s.removed,
            np.zeros(0, np.int64),
            np.zeros((0, 4), np.int64),
            np.zeros(0, np.int8),
            s.pend_e,
            s.pend_quad,
        )
    with pytest.raises(ValueError):
        C.lawson_region(
            s.T,
            s.H,
            s.fixed,
            s.made,
            xy,
            s.stack,
            s.instack,
            signs,
            s.removed,
            s.stack,
            0,
            len(tris) + 1,
            0,
            -1,
            np.zeros(4, np.int64),
        )
    with pytest.raises(ValueError):
        C.edge_flags(H, signs[:3])
    full = np.zeros(3, np.int64)  # a push onto a full stack raises; a refused one does not
    with pytest.raises(ValueError):
        C._push(full, 3, np.zeros(6, np.uint8), np.array([3, -1, -1, 0, -1, -1]), np.zeros(6, np.uint8), 0)
    assert C._push(full, 3, np.zeros(6, np.uint8), np.array([3, -1, -1, 0, -1, -1]), np.zeros(6, np.uint8), 1) == 3


# --------------------------------------------------------------------------
# the rebuild: insertion order, build, finish, reconcile, placement in the input's slots


def _build_inputs():
    rng = np.random.default_rng(3)
    p = meshgen.random_points(1500, 2)
    g, _ = meshgen.grid(15, 9, seed=0)
    ring = np.array(
        [[5.0, 0], [0, 5], [-5, 0], [0, -5]]
        + [[sx * a, sy * b] for a, b in ((3, 4), (4, 3)) for sx in (1, -1) for sy in (1, -1)]
    )
    return {
        "random": (p, np.arange(len(p))),
        "subset": (p, np.arange(0, len(p), 3)),
        "grid": (g, np.arange(len(g))),
        "ring": (ring, np.arange(len(ring))),
        "tiny": (p * 2.0**-250, np.arange(len(p))),
        "huge": (p * 2.0**250, np.arange(len(p))),
        "collinear": (np.array([[0.0, 0], [1, 1], [2, 2], [3, 3]]), np.arange(4)),
        "duplicate": (np.vstack([p, p[:1]]), np.arange(len(p) + 1)),
        "undecided": (np.vstack([rng.uniform(-1, 1, (15, 2)) * 1e-300, [[1e300, 0], [-1e300, 1e300]]]), np.arange(17)),
        "two": (p[:2], np.arange(2)),
    }


@pytest.mark.parametrize("index", [np.int32, np.int64])
@pytest.mark.parametrize("name", list(_build_inputs()))
def test_rebuild_and_finish_are_c_s(name, index):
    p, ids = _build_inputs()[name]
    px, py = np.ascontiguousarray(p[:, 0]), np.ascontiguousarray(p[:, 1])
    outs = []
    for K in MODULES:
        got = {"order": K.insertion_order(px, py, ids)}
        for cancel in (0, 1):
            T, H, m, order, q, status, degenerate = K.rebuild(px, py, ids, np.array([cancel]), np.zeros(0, index))
            got.update(
                {
                    f"T{cancel}": T[: 3 * m],
                    f"H{cancel}": H[: 3 * m],
                    f"m{cancel}": np.int64(m),
                    f"build_order{cancel}": order,
                    f"q{cancel}": q,
                    f"status{cancel}": np.int64(status),
                    f"degenerate{cancel}": np.bool_(degenerate),
                    f"dtype{cancel}": np.array(str(T.dtype)),
                }
            )
            if status == K.BUILD_OK:
                tri, keys = K.finish(T, H, m, order, np.int64(len(p)))
                got.update({f"tri{cancel}": tri, f"keys{cancel}": keys})
        outs.append(got)
    if name == "undecided":  # C gives up; Python builds it, exactly
        assert np.array_equal(outs[0]["order"], outs[1]["order"])
        assert outs[0]["status0"] == C.BUILD_UNDECIDED and outs[1]["status0"] == PY.BUILD_OK
        assert outs[1]["status1"] == PY.BUILD_CANCELLED
        tri = outs[1]["tri0"]
        assert oracle.mesh_problems(p, tri) == [] and oracle.is_delaunay(p, tri)
        return
    _assert_same(outs[0], outs[1], name)
    expected = {
        "collinear": C.BUILD_COLLINEAR,
        "two": C.BUILD_COLLINEAR,
        "duplicate": C.BUILD_DUPLICATE,
    }.get(name, C.BUILD_OK)
    assert outs[0]["status0"] == expected and outs[0]["status1"] in (C.BUILD_CANCELLED, expected)
    assert str(outs[0]["dtype0"]) == np.dtype(index).name
    if expected == C.BUILD_OK and index is np.int32 and name not in ("tiny", "huge"):  # (the oracle is slow)
        tri = outs[0]["tri0"]
        if name == "subset":  # (the other points are not in it)
            ref = ids[meshgen.scipy_delaunay(p[ids])]
            assert {tuple(sorted(t)) for t in tri.tolist()} == {tuple(sorted(t)) for t in ref.tolist()}
        else:
            assert oracle.mesh_problems(p, tri) == [] and oracle.is_delaunay(p, tri)
        assert bool(outs[0]["degenerate0"]) == (name in ("grid", "ring"))


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_reconcile_and_placement_are_c_s(seed):
    """A cocircular grid, flipped: the build is degenerate, reconcile brings in the input's Delaunay edges."""
    pts, tris = meshgen.grid(14 + seed, 10, seed=seed)
    bad = meshgen.perturbed(pts, tris, 40, seed)
    xy, tin, H, signs = _validated(pts, bad)
    n, m = len(xy), len(tin)
    nn = np.int64(n)
    outs = []
    for K in MODULES:
        flags = K.edge_flags(H, signs)
        T, HH, mm, order, q, status, degenerate = K.rebuild(
            xy[:, 0].copy(), xy[:, 1].copy(), np.arange(n), np.zeros(1, np.int64), np.zeros(0, np.int32)
        )
        assert status == K.BUILD_OK and degenerate
        tri, rebuilt_keys = K.finish(T, HH, mm, order, nn)
        ikeys = np.full(3 * m, -7, np.int64)
        ni = K.input_edge_keys(tin, flags, nn, ikeys)
        ikeys = ikeys[:ni]
        missing = K.sorted_difference(np.sort(ikeys), np.sort(rebuilt_keys))
        rank = np.empty(n, np.int64)
        rank[order] = np.arange(len(order))
        rstatus, flips = K.reconcile(T, HH, mm, q, rank[missing // nn], rank[missing % nn])
        tri2, keys2 = K.finish(T, HH, mm, order, nn)
        out = np.full((m, 3), -5, np.int64)
        src = np.full(m, -5, np.int64)
        K.rebuild_stats(tri2, tin, flags, out, src)
        a, b = keys2.copy(), ikeys.copy()
        na, nb = K.shared_candidates(a, b)
        common = K.count_common(np.sort(a[:na]), np.sort(b[:nb]))
        outs.append(
            dict(
                flags=flags,
                ikeys=ikeys,
                missing=missing,
                rstatus=np.int64(rstatus),
                flips=np.int64(flips),
                T=T[: 3 * mm],
                H=HH[: 3 * mm],
                tri2=tri2,
                keys2=keys2,
                out=out,
                src=src,
                a=a[:na],
                b=b[:nb],
                common=np.int64(common),
            )
        )
    _assert_same(outs[0], outs[1], seed)
    r = outs[0]
    assert r["rstatus"] == C.BUILD_OK and len(r["missing"]) > 0 and r["flips"] > 0
    assert oracle.mesh_problems(pts, r["out"]) == [] and oracle.is_delaunay(pts, r["out"])
    # against brute force: every input edge that is not failing and ends up in the result is counted common
    edges = lambda tt: {(min(u, v), max(u, v)) for x, y, z in tt.tolist() for u, v in ((x, y), (y, z), (z, x))}  # noqa: E731
    kept = {int(k) for k in r["ikeys"]} & {u * n + v for u, v in edges(r["out"])}
    assert int(r["common"]) == len(kept)
    by_set = {tuple(sorted(t)): i for i, t in reversed(list(enumerate(tin.tolist())))}
    assert r["src"].tolist() == [by_set.get(tuple(sorted(t)), -1) for t in r["out"].tolist()]


# --------------------------------------------------------------------------
# insertion: push, walk; the sweep; the statistics of an insertion


@pytest.mark.parametrize("seed", [0, 1])
def test_walk_and_push_are_c_s(seed):
    xy, tris, H, signs = _validated(*_case("random", seed))
    rng = np.random.default_rng(seed)
    m, T = len(tris), tris.reshape(-1).copy()
    px, py = xy[:, 0].copy(), xy[:, 1].copy()
    edge = rng.integers(0, 3 * m, 40)
    queries = np.vstack(
        [
            rng.uniform(-0.2, 1.2, (60, 2)),  # inside and outside
            xy[rng.integers(0, len(xy), 20)],  # on vertices
            (xy[T[edge]] + xy[T[np.where(edge % 3 == 2, edge - 2, edge + 1)]]) / 2,
        ]
    )  # (near) edges
    starts = rng.integers(0, m, len(queries))
    pushed = rng.permutation(3 * m)[:200].tolist() * 2  # (each twice: the second is already queued)
    got = []
    for K in MODULES:
        walks = [
            tuple(K.walk(T, H, px, py, int(t), float(qx), float(qy), 12345 + i, 4 * m + 100))
            for i, (t, (qx, qy)) in enumerate(zip(starts, queries))
        ]
        walks.append(tuple(K.walk(T, H, px, py, 0, 0.5, 0.5, 7, 1)))  # the step limit
        stack, instack, fixed = np.zeros(3 * m, np.int64), np.zeros(3 * m, np.uint8), np.zeros(3 * m, np.uint8)
        fixed[::7] = 1
        sp = 0
        for e in pushed:
            sp = K._push(stack, sp, instack, H, fixed, e)
        got.append((walks, sp, stack.copy(), instack.copy()))
    assert got[0][0] == got[1][0] and got[0][1] == got[1][1]
    assert np.array_equal(got[0][2], got[1][2]) and np.array_equal(got[0][3], got[1][3])
    assert {w[0] for w in got[0][0]} >= {0, 2, 4, 5}  # inside, outside, step limit, on a vertex


@pytest.mark.parametrize("name", ["random", "grid", "collinear", "undecided"])
def test_sweep_is_c_s(name):
    rng = np.random.default_rng(5)
    if name == "random":
        pts = meshgen.random_points(800, 4)
    elif name == "grid":  # collinear runs, the first points among them
        pts = meshgen.grid(12, 9, seed=0)[0]
    elif name == "collinear":
        pts = np.c_[np.arange(10.0), 2 * np.arange(10.0)]
    else:
        pts = np.vstack([rng.uniform(-1, 1, (15, 2)) * 1e-300, [[1e300, 0], [-1e300, 1e300], [0, -1e300]]])
    order = np.lexsort((pts[:, 1], pts[:, 0]))
    px, py = pts[:, 0].copy(), pts[:, 1].copy()
    got = []
    for K in MODULES:
        T, H = np.full(6 * len(pts), -3, np.int64), np.full(6 * len(pts), -1, np.int64)
        m = int(K.sweep(order, px, py, T, H))
        got.append((m, T, H))
    if name == "undecided":  # C gives up (the caller's Python sweep takes over); Python sweeps, exactly
        assert got[0][0] == -1
        got = got[1:]
    else:
        assert got[0][0] == got[1][0]
        assert np.array_equal(got[0][1], got[1][1]) and np.array_equal(got[0][2], got[1][2])
    m = got[0][0]
    assert m == {"collinear": -2}.get(name, m)
    if name != "collinear":
        assert m > 0
        tri = got[0][1][: 3 * m].reshape(-1, 3)
        assert oracle.mesh_problems(pts, tri) == [] and oracle.area2(pts, tri) == oracle.hull_area2(pts)


@pytest.mark.parametrize("seed", [0, 1])
def test_stats_in_place_is_c_s(seed):
    xy, tris, H, signs = _validated(*_case("random", seed))
    s = _State(C, xy, tris, H, signs)
    s.ctl[C.SEED] = C.SEED_SIGNS
    s.lawson()
    m, n = len(tris), len(xy)
    keep = np.random.default_rng(seed).random(m) > 0.1
    tris_in = tris[: m - 30]  # the last slots play new triangles
    got = [K.stats_in_place(s.T, s.H, keep, tris_in, n) for K in MODULES]
    assert np.array_equal(got[0][0], got[1][0]) and got[0][1] == got[1][1]
    by_set = {tuple(sorted(t)): i for i, t in reversed(list(enumerate(tris_in.tolist())))}
    out = s.T.reshape(-1, 3)[keep]
    assert got[0][0].tolist() == [by_set.get(tuple(sorted(t)), -1) for t in out.tolist()]


# --------------------------------------------------------------------------
# whole repairs: the same result from the C kernels and the Python ones


def _repairs():
    pts, tris = meshgen.random_delaunay(700, 21)
    yield "flipped", pts, meshgen.perturbed(pts, tris, 120, 21), {}
    yield "sweep (far: rebuilt)", pts, meshgen.sweep_triangulation(pts), {}
    g, gt = meshgen.grid(14, 11, seed=2)
    yield "grid flipped (reconcile)", g, meshgen.perturbed(g, gt, 40, 2), {"far_hint": True}
    inner = np.flatnonzero((np.abs(pts - 0.5) < 0.3).all(axis=1))[::4]  # left out, inside: inserted
    rest = np.setdiff1d(np.arange(len(pts)), inner)
    yield "unused points", pts, rest[meshgen.scipy_delaunay(pts[rest])], {}
    yield "unused points, constrained", pts, rest[meshgen.scipy_delaunay(pts[rest])], {"mode": "constrained"}
    yield "half the triangles", pts, tris[: len(tris) // 2], {}
    yield "bare points", pts, np.zeros((0, 3), np.int64), {}
    yield "constrained", pts, meshgen.perturbed(pts, tris, 120, 21), {"mode": "constrained"}
    p, t = _extreme(0)
    yield "extreme", p, t, {}


@pytest.mark.parametrize("name, pts, tris, how", list(_repairs()), ids=lambda v: v if isinstance(v, str) else "")
def test_whole_repairs_are_the_same_on_both_kernels(monkeypatch, name, pts, tris, how):
    import delcheck
    import delcheck.engine as dispatch
    from delcheck._repair import cpu, far, kernels

    monkeypatch.setattr(dispatch, "COMPILED_MIN_TRIANGLES", 0)
    monkeypatch.setattr(dispatch, "REPAIR_LARGE_TRIANGLES", 0)
    monkeypatch.setattr(cpu, "second_core_idle", lambda: False)
    if "far_hint" in how:
        monkeypatch.setattr(far, "looks_far", lambda *a: how["far_hint"])
        monkeypatch.setattr(far, "FAR_FAILING_FRACTION", 0.0)
    mode = how.get("mode", "delaunay")
    results = []
    for compiled in (True, False):
        with monkeypatch.context() as mp:
            if not compiled:
                mp.setattr(kernels, "core", lambda: None)  # repair's kernels Python
            results.append(delcheck.repair(pts, tris, mode=mode))
    a, b = results
    if name == "extreme":  # C's undecided predicates take other paths: the same triangles, in other slots
        assert {tuple(sorted(t)) for t in a.triangles.tolist()} == {tuple(sorted(t)) for t in b.triangles.tolist()}
        assert oracle.is_delaunay(pts, b.triangles) and a.exact_fallbacks > 0 and b.exact_fallbacks == 0
        return
    for field in ("triangles", "source_triangles", "lines"):
        assert np.array_equal(getattr(a, field), getattr(b, field)), (name, field)
    for field in ("flips", "inserted_points", "triangles_added", "edges_changed", "rebuilt", "exact_fallbacks"):
        assert getattr(a, field) == getattr(b, field), (name, field)
