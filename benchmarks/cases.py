"""Benchmark inputs, generated once with fixed seeds and cached on disk.

Every case is a set of files in ``benchmarks/.cache/<tag>/``:

=================  ============================================================
``delaunay``       N uniform random points in the unit square (seed 20240601),
                   their Delaunay triangulation by Triangle ('Q'); binary PLY,
                   OBJ, and ``.points.npy`` / ``.triangles.npy`` for the peers.
``flipped10``      the same mesh with 10% of its interior edges flipped (only
                   flips whose quad is strictly convex); binary PLY.
``sweep``          the x-sorted sweep triangulation of the same points: each
                   point, in x order, joined to the hull edges it sees. Far from
                   Delaunay (about 13 flips per vertex); binary PLY.
``grid``           a 1000 x 1000 grid, coordinates i*0.001, every square split
                   by the same diagonal: every diagonal is exactly cocircular
                   (the four corners of an axis-aligned rectangle always are,
                   whatever their float coordinates); binary PLY.
``small``          1000 random points (seed 7), Delaunay; binary PLY.
=================  ============================================================

Generation checks what it makes: every triangle strictly counter-clockwise
(float orientation outside Shewchuk's error bound, or an exact rational
check), the triangle count 2n - 2 - h of a triangulation of the convex hull,
and no edge used by more than two triangles.
"""

from __future__ import annotations

import json
import os
import sys
import time
from fractions import Fraction
from pathlib import Path

import numpy as np
from meshfiles import write_obj, write_ply

GENERATOR_VERSION = 1
SEED_POINTS = 20240601
SEED_FLIPS = 99
SEED_SMALL = 7
EPS = np.finfo(np.float64).eps / 2
CCW_ERRBOUND = (3.0 + 16.0 * EPS) * EPS  # Shewchuk's ccwerrboundA


def log(msg: str) -> None:
    print(f"[cases] {msg}", flush=True)


# ---------------------------------------------------------------- geometry helpers


def orient_certain(a, b, c) -> np.ndarray:
    """Per row: +1 / -1 when float orientation is certain, 0 when it is not."""
    detleft = (a[:, 0] - c[:, 0]) * (b[:, 1] - c[:, 1])
    detright = (a[:, 1] - c[:, 1]) * (b[:, 0] - c[:, 0])
    det = detleft - detright
    bound = CCW_ERRBOUND * (np.abs(detleft) + np.abs(detright))
    return np.where(det > bound, 1, np.where(det < -bound, -1, 0))


def _orient_exact(a, b, c) -> int:
    ax, ay, bx, by, cx, cy = (Fraction(float(v)) for v in (*a, *b, *c))
    d = (ax - cx) * (by - cy) - (ay - cy) * (bx - cx)
    return (d > 0) - (d < 0)


def check_triangulation(points: np.ndarray, tri: np.ndarray, name: str) -> None:
    """Raise unless every triangle is strictly CCW and the mesh is a hull triangulation."""
    o = orient_certain(points[tri[:, 0]], points[tri[:, 1]], points[tri[:, 2]])
    unsure = np.flatnonzero(o == 0)
    for t in unsure:
        if _orient_exact(*points[tri[t]]) <= 0:
            raise RuntimeError(f"{name}: triangle {t} is not counter-clockwise")
    if (o < 0).any():
        raise RuntimeError(f"{name}: {(o < 0).sum()} clockwise triangles")
    n = len(points)
    e = np.sort(np.stack([tri, np.roll(tri, -1, axis=1)], axis=2).reshape(-1, 2), axis=1)
    keys = e[:, 0].astype(np.int64) * n + e[:, 1]
    _, counts = np.unique(keys, return_counts=True)
    if counts.max() > 2:
        raise RuntimeError(f"{name}: non-manifold edges")
    h = int((counts == 1).sum())
    if len(tri) != 2 * n - 2 - h:
        raise RuntimeError(f"{name}: {len(tri)} triangles, expected 2n-2-h = {2 * n - 2 - h}")


# ---------------------------------------------------------------- the sweep triangulation


def _sweep(x, y, order, errbound):
    """The monotone chains in plain Python (lists: several times faster than indexing arrays)."""
    x, y = x.tolist(), y.tolist()
    tri: list[tuple[int, int, int]] = []
    upper: list[int] = []
    lower: list[int] = []
    unsure = 0
    for p in order.tolist():
        px = x[p]
        py = y[p]
        # upper chain: pop while the last edge turns left seen from p (p above its line)
        while len(upper) >= 2:
            a = upper[-2]
            b = upper[-1]
            l = (x[a] - px) * (y[b] - py)
            r = (y[a] - py) * (x[b] - px)
            det = l - r
            bound = errbound * (abs(l) + abs(r))
            if det > bound:
                tri.append((a, b, p))
                upper.pop()
            else:
                if det >= -bound:
                    unsure += 1
                break
        upper.append(p)
        while len(lower) >= 2:
            a = lower[-2]
            b = lower[-1]
            l = (x[a] - px) * (y[b] - py)
            r = (y[a] - py) * (x[b] - px)
            det = l - r
            bound = errbound * (abs(l) + abs(r))
            if det < -bound:
                tri.append((b, a, p))
                lower.pop()
            else:
                if det <= bound:
                    unsure += 1
                break
        lower.append(p)
    return np.array(tri, dtype=np.int32).reshape(-1, 3), unsure


def sweep_triangulation(points: np.ndarray) -> np.ndarray:
    """Triangles of the x-sorted sweep (Andrew's monotone chain, emitting a triangle per pop)."""
    x = np.ascontiguousarray(points[:, 0])
    y = np.ascontiguousarray(points[:, 1])
    order = np.lexsort((y, x)).astype(np.int64)
    tri, unsure = _sweep(x, y, order, CCW_ERRBOUND)
    if unsure:
        # a near-collinear hull turn the float test cannot decide; never seen with the fixed seeds
        raise RuntimeError(f"sweep: {unsure} orientation tests undecided in floating point; change the seed")
    return tri


# ---------------------------------------------------------------- flipping edges


def _interior_edges(tri: np.ndarray, n: int):
    """For each interior edge: (t1, k1, t2, k2), half-edge k of triangle t being tri[t,k] -> tri[t,k+1]."""
    a = tri.reshape(-1)
    b = np.roll(tri, -1, axis=1).reshape(-1)
    lo = np.minimum(a, b).astype(np.int64)
    hi = np.maximum(a, b).astype(np.int64)
    keys = lo * n + hi
    order = np.argsort(keys, kind="stable")
    sk = keys[order]
    pair = np.flatnonzero(sk[1:] == sk[:-1])
    h1, h2 = order[pair], order[pair + 1]
    return h1 // 3, h1 % 3, h2 // 3, h2 % 3, sk[pair]


def flip_fraction(points: np.ndarray, tri: np.ndarray, fraction: float, seed: int) -> np.ndarray:
    """Flip `fraction` of the interior edges: rounds of random independent convex flips."""
    rng = np.random.default_rng(seed)
    n = len(points)
    tri = tri.copy()
    _, _, _, _, original = _interior_edges(tri, n)
    target = int(round(fraction * len(original)))
    flipped_keys = np.empty(0, dtype=np.int64)  # diagonals made by a flip: never flipped back
    rounds = 0
    while True:
        t1, k1, t2, k2, keys = _interior_edges(tri, n)
        gone = len(original) - int(np.isin(original, keys, assume_unique=True).sum())
        if gone >= target or rounds > 50:
            break
        rounds += 1
        a = tri[t1, k1]
        b = tri[t1, (k1 + 1) % 3]
        c = tri[t1, (k1 + 2) % 3]
        d = tri[t2, (k2 + 2) % 3]
        # the quad a, d, b, c (counter-clockwise); the flip makes (a, d, c) and (d, b, c)
        pa, pb, pc, pd = points[a], points[b], points[c], points[d]
        convex = (orient_certain(pa, pd, pc) > 0) & (orient_certain(pd, pb, pc) > 0)
        convex &= ~np.isin(keys, flipped_keys)
        cand = np.flatnonzero(convex)
        prio = np.full(len(t1), -1.0)
        prio[cand] = rng.random(len(cand))
        # an edge is taken when its priority is the highest among all edges of both its triangles
        best = np.full(len(tri), -1.0)
        np.maximum.at(best, t1, prio)
        np.maximum.at(best, t2, prio)
        take = cand[(prio[cand] == best[t1[cand]]) & (prio[cand] == best[t2[cand]])]
        take = rng.permutation(take)[: target - gone]
        if len(take) == 0:
            break
        tri[t1[take]] = np.stack([a[take], d[take], c[take]], axis=1)
        tri[t2[take]] = np.stack([d[take], b[take], c[take]], axis=1)
        new = np.minimum(c[take], d[take]).astype(np.int64) * n + np.maximum(c[take], d[take])
        flipped_keys = np.union1d(flipped_keys, new)
    log(f"flipped {gone} of {len(original)} interior edges ({100 * gone / len(original):.1f}%) in {rounds} round(s)")
    return tri


# ---------------------------------------------------------------- the grid


def grid_mesh(k: int = 1000, step: float = 0.001):
    i = np.arange(k, dtype=np.float64) * step
    X, Y = np.meshgrid(i, i, indexing="xy")  # vertex id = row * k + col
    points = np.stack([X.ravel(), Y.ravel()], axis=1)
    r, c = np.meshgrid(np.arange(k - 1), np.arange(k - 1), indexing="ij")
    v00 = (r * k + c).ravel()
    v10, v01, v11 = v00 + 1, v00 + k, v00 + k + 1  # +x, +y, +x+y
    # each square split by its (v00, v11) diagonal, both triangles counter-clockwise
    tri = np.concatenate([np.stack([v00, v10, v11], 1), np.stack([v00, v11, v01], 1)]).astype(np.int32)
    return points, tri


# ---------------------------------------------------------------- the cache


def delaunay(points: np.ndarray) -> np.ndarray:
    import triangle

    return triangle.triangulate({"vertices": points}, "Q")["triangles"].astype(np.int32)


def _save(d: Path, name: str, points, tri, obj: bool = False) -> None:
    np.save(d / f"{name}.points.npy", points)
    np.save(d / f"{name}.triangles.npy", tri)
    write_ply(d / f"{name}.ply", points, tri)
    if obj:
        write_obj(d / f"{name}.obj", points, tri)


def _fresh(d: Path, meta: dict) -> bool:
    try:
        return json.loads((d / "meta.json").read_text()) == meta
    except (OSError, ValueError):
        return False


def random_cases(cache: Path, n: int, with_derived: bool = True) -> Path:
    """delaunay (+ flipped10, sweep when with_derived) for n random points; returns the directory."""
    d = cache / f"random_{n}"
    meta = {"version": GENERATOR_VERSION, "n": n, "seed": SEED_POINTS, "derived": with_derived}
    if _fresh(d, meta):
        return d
    d.mkdir(parents=True, exist_ok=True)
    (d / "meta.json").unlink(missing_ok=True)
    t0 = time.perf_counter()
    points = np.random.default_rng(SEED_POINTS).random((n, 2))
    tri = delaunay(points)
    check_triangulation(points, tri, "delaunay")
    _save(d, "delaunay", points, tri, obj=with_derived)
    log(f"{d.name}: delaunay, {len(tri)} triangles ({time.perf_counter() - t0:.1f} s)")
    if with_derived:
        t0 = time.perf_counter()
        ftri = flip_fraction(points, tri, 0.10, SEED_FLIPS)
        check_triangulation(points, ftri, "flipped10")
        _save(d, "flipped10", points, ftri)
        log(f"{d.name}: flipped10 ({time.perf_counter() - t0:.1f} s)")
        t0 = time.perf_counter()
        stri = sweep_triangulation(points)
        log(f"{d.name}: sweep {time.perf_counter() - t0:.1f} s")
        check_triangulation(points, stri, "sweep")
        _save(d, "sweep", points, stri)
        log(f"{d.name}: sweep, {len(stri)} triangles ({time.perf_counter() - t0:.1f} s)")
    (d / "meta.json").write_text(json.dumps(meta))
    return d


def fixed_cases(cache: Path) -> Path:
    """grid (1000 x 1000) and small (1000 random points)."""
    d = cache / "fixed"
    meta = {"version": GENERATOR_VERSION, "grid": 1000, "small": 1000, "seed": SEED_SMALL}
    if _fresh(d, meta):
        return d
    d.mkdir(parents=True, exist_ok=True)
    (d / "meta.json").unlink(missing_ok=True)
    points, tri = grid_mesh()
    check_triangulation(points, tri, "grid")
    _save(d, "grid", points, tri)
    p = np.random.default_rng(SEED_SMALL).random((1000, 2))
    t = delaunay(p)
    check_triangulation(p, t, "small")
    _save(d, "small", p, t)
    log("fixed: grid and small")
    (d / "meta.json").write_text(json.dumps(meta))
    return d


def main(argv=None) -> int:
    import argparse

    ap = argparse.ArgumentParser(description="Generate (or find cached) benchmark inputs.")
    ap.add_argument("points", nargs="?", type=float, default=None, help="random points N: delaunay, flipped10, sweep")
    ap.add_argument("--cache", type=Path, default=Path(__file__).resolve().parent / ".cache")
    ap.add_argument("--fixed", action="store_true", help="also the grid and the 1000-point case")
    ap.add_argument("--delaunay-only", action="store_true", help="only the delaunay PLY of the random points")
    args = ap.parse_args(argv)
    if args.points is None and not args.fixed:
        args.points, args.fixed = 1e5, True
    if args.points is not None:
        print(random_cases(args.cache, int(args.points), with_derived=not args.delaunay_only))
    if args.fixed:
        print(fixed_cases(args.cache))
    return 0


if __name__ == "__main__":  # python benchmarks/cases.py [N] [--fixed]: generate, print the directories
    sys.stdout.flush()
    os._exit(main())  # skip interpreter teardown of large arrays
