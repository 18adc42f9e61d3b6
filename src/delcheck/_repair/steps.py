"""The steps of a repair in place: close the hull by ears, locate and insert points.

The flips themselves are :meth:`delcheck._repair.work.Work.lawson`.
"""

from __future__ import annotations

from collections import deque

import numpy as np

from ..errors import InternalError
from ..mesh import next_halfedge, prev_halfedge
from ..predicates import orient2d, orient2d_scalar
from .kernels import (
    WALK_INSIDE,
    WALK_LOST,
    WALK_ON_EDGE,
    WALK_ON_VERTEX,
    WALK_OUTSIDE,
    WALK_UNDECIDED,
)
from .work import Work


def hilbert_order(points: np.ndarray, ids: np.ndarray) -> np.ndarray:
    """``ids`` sorted along a Hilbert curve of their coordinate ranks (locality for walks)."""
    if len(ids) <= 2:
        return ids
    bits = 16
    side = 1 << bits

    def rank(v):
        r = np.empty(len(v), dtype=np.int64)
        r[np.argsort(v, kind="stable")] = np.arange(len(v))
        return (r * (side - 1)) // max(len(v) - 1, 1)

    x, y = rank(points[ids, 0]), rank(points[ids, 1])
    d = np.zeros(len(ids), dtype=np.int64)
    s = side // 2
    while s > 0:
        rx = (x & s) > 0
        ry = (y & s) > 0
        d += s * s * ((3 * rx.astype(np.int64)) ^ ry.astype(np.int64))
        flip = ~ry & rx
        x = np.where(flip, side - 1 - x, x)
        y = np.where(flip, side - 1 - y, y)
        swap = ~ry
        x, y = np.where(swap, y, x), np.where(swap, x, y)
        s //= 2
    return ids[np.argsort(d, kind="stable")]


def fill_hull(w: Work, mark_outside: bool) -> tuple[bool, int]:
    """Close boundary ears until no boundary right turn remains.

    Returns ``(complete, loops)``: whether every right turn was closed, and the
    number of boundary loops left (1 when the outer loop is the convex hull
    and every hole is closed).
    """
    n3 = 3 * w.m
    H = w.H
    boundary = [int(e) for e in np.flatnonzero(H[:n3] < 0)]
    if not boundary:
        return True, 0
    T = w.T
    starts: dict[int, set[int]] = {}
    for e in boundary:
        starts.setdefault(int(T[e]), set()).add(e)
    bv = np.array(sorted(starts), dtype=np.int64)
    bx, by = w.px[bv], w.py[bv]
    P = w.points

    def blocked(a, b, c):
        xs = (w.px[a], w.px[b], w.px[c])
        ys = (w.py[a], w.py[b], w.py[c])
        near = np.flatnonzero((bx >= min(xs)) & (bx <= max(xs)) & (by >= min(ys)) & (by <= max(ys)))
        near = near[(bv[near] != a) & (bv[near] != b) & (bv[near] != c)]
        if len(near) == 0:
            return False
        q = P[bv[near]]
        inside = (orient2d(P[a], P[c], q) >= 0) & (orient2d(P[c], P[b], q) >= 0) & (orient2d(P[b], P[a], q) >= 0)
        return bool(inside.any())

    queue = deque(sorted(boundary))
    added = True
    while added:
        added = False
        while queue:
            e1 = queue.popleft()
            if e1 >= 3 * w.m or w.H[e1] >= 0:
                continue
            e2 = w.succ(e1)
            a, b, c = int(w.T[e1]), int(w.T[next_halfedge(e1)]), int(w.T[next_halfedge(e2)])
            if a == c or w.orient(a, b, c) >= 0:
                continue
            if len(starts.get(b, ())) > 1:  # a pinch vertex: other boundary edges may cut in
                continue
            if blocked(a, b, c):
                continue
            closing = next((x for x in starts.get(c, ()) if int(w.T[next_halfedge(x)]) == a), -1)
            t = w.m
            w.reserve(1)
            w.m += 1
            T, H = w.T, w.H
            T[3 * t], T[3 * t + 1], T[3 * t + 2] = a, c, b
            x0, x1, x2 = 3 * t, 3 * t + 1, 3 * t + 2  # a -> c, c -> b, b -> a
            H[x1], H[e2] = e2, x1
            H[x2], H[e1] = e1, x2
            w.outside[t] = mark_outside
            starts[a].discard(e1)
            starts[b].discard(e2)
            if not starts[b]:
                del starts[b]
            if closing >= 0:
                H[x0], H[closing] = closing, x0
                starts[c].discard(closing)
                if not starts[c]:
                    del starts[c]
            else:
                H[x0] = -1
                starts[a].add(x0)
            if not starts.get(a):
                starts.pop(a, None)
            added = True
            for v in (a, c):
                for x in list(starts.get(v, ())):
                    queue.append(w.pred(x))
                    queue.append(x)
        if added:
            queue = deque(sorted(x for s in starts.values() for x in s))
    rest = sorted(x for s in starts.values() for x in s)
    complete = True
    for e in rest:
        a, b, c = int(w.T[e]), int(w.T[next_halfedge(e)]), int(w.T[next_halfedge(w.succ(e))])
        if w.orient(a, b, c) < 0:
            complete = False
            break
    seen = set()
    loops = 0
    for e in rest:
        if e in seen:
            continue
        loops += 1
        x = e
        while x not in seen:
            seen.add(x)
            x = w.succ(x)
    return complete, loops


def walk_exact(w: Work, t: int, v: int, seed: int, max_steps: int):
    """The ``walk`` kernel with Python-exact orientation (for undecided kernels)."""
    came = -1
    px, py = w.xy_lists
    qx, qy = px[v], py[v]
    T, H = w.T, w.H
    for _ in range(max_steps):
        base = 3 * t
        seed = (seed * 1103515245 + 12345) & 0x7FFFFFFF
        r = (seed >> 16) % 3
        moved = False
        zeros, zero_e = 0, -1
        for k in range(3):
            e = base + (r + k) % 3
            if e == came:
                continue
            a, b = int(T[e]), int(T[next_halfedge(e)])
            o = orient2d_scalar(px[a], py[a], px[b], py[b], qx, qy)
            if o < 0:
                tw = int(H[e])
                if tw < 0:
                    return WALK_OUTSIDE, e, seed
                came, t, moved = tw, tw // 3, True
                break
            if o == 0:
                zeros, zero_e = zeros + 1, e
        if not moved:
            if zeros == 0:
                return WALK_INSIDE, base, seed
            return (WALK_ON_EDGE if zeros == 1 else WALK_ON_VERTEX), zero_e, seed
    return WALK_LOST, -1, seed


def locate_brute(w: Work, v: int):
    """Exact location of vertex ``v`` among all current triangles (vectorised)."""
    P = w.points
    tris = w.T[: 3 * w.m].reshape(-1, 3)
    q = P[v]
    o = np.stack(
        [
            orient2d(P[tris[:, 0]], P[tris[:, 1]], q),
            orient2d(P[tris[:, 1]], P[tris[:, 2]], q),
            orient2d(P[tris[:, 2]], P[tris[:, 0]], q),
        ],
        axis=1,
    )
    hit = np.flatnonzero((o >= 0).all(axis=1))
    if len(hit) == 0:
        return WALK_OUTSIDE, -1
    t = int(hit[0])
    zeros = np.flatnonzero(o[t] == 0)
    if len(zeros) == 0:
        return WALK_INSIDE, 3 * t
    if len(zeros) == 1:
        return WALK_ON_EDGE, 3 * t + int(zeros[0])
    return WALK_ON_VERTEX, 3 * t + int(zeros[0])


def extend_hull(w: Work, e0: int, v: int) -> list[int]:
    """Join ``v`` (outside a convex boundary, right of boundary half-edge ``e0``) to all hull edges it sees."""
    T = w.T
    first = e0
    while True:
        g = w.pred(first)
        if g == e0 or w.orient(int(T[g]), int(T[next_halfedge(g)]), v) >= 0:
            break
        first = g
    chain = [first]
    while True:
        x = w.succ(chain[-1])
        if x == first or w.orient(int(T[x]), int(T[next_halfedge(x)]), v) >= 0:
            break
        chain.append(x)
    w.reserve(len(chain))
    T, H = w.T, w.H
    out: list[int] = []
    prev_spoke = -1
    for x in chain:
        u, vv = int(T[x]), int(T[next_halfedge(x)])
        t = w.m
        w.m += 1
        b = 3 * t
        T[b], T[b + 1], T[b + 2] = vv, u, v
        H[b], H[x] = x, b
        if prev_spoke >= 0:
            H[b + 1], H[prev_spoke] = prev_spoke, b + 1
        else:
            H[b + 1] = -1
        H[b + 2] = -1
        prev_spoke = b + 2
        w.fixed[b : b + 3] = 0
        w.outside[t] = False
        out.extend((b, b + 1, b + 2))
    return out


def insert_points(w: Work, order: np.ndarray, constrained: bool, convex_fill: bool, line_set) -> list[int]:
    """Insert the vertices ``order`` one by one; returns the ones left out (outside the domain)."""
    skipped = []
    t = 0
    # Start in a triangle of the domain.
    inside = np.flatnonzero(~w.outside[: w.m])
    if len(inside):
        t = int(inside[0])
    for v in order.tolist():
        max_steps = 4 * w.m + 100
        status, e, w.seed = w.rk.walk(w.T, w.H, w.px, w.py, t, w.px[v], w.py[v], w.seed, max_steps)
        if status == WALK_UNDECIDED:
            w.exact_fallbacks += 1
            status, e, w.seed = walk_exact(w, t, v, w.seed, max_steps)
        if status == WALK_LOST or (status == WALK_OUTSIDE and not convex_fill):
            status, e = locate_brute(w, v)
        if status == WALK_ON_VERTEX:
            raise InternalError(f"point {v} coincides with a vertex of the triangulation")
        if status == WALK_OUTSIDE:
            if constrained:
                skipped.append(v)
                continue
            new = extend_hull(w, e, v)
        elif status == WALK_INSIDE:
            tri = e // 3
            if w.outside[tri]:
                skipped.append(v)
                continue
            a, b, c = (int(x) for x in w.T[3 * tri : 3 * tri + 3])
            new = w.replace([tri], [(a, b, v), (b, c, v), (c, a, v)], outside_flags=[False] * 3)
        else:
            tw = int(w.H[e])
            t1 = e // 3
            a, b = int(w.T[e]), int(w.T[next_halfedge(e)])
            c = int(w.T[prev_halfedge(e)])
            f = int(w.fixed[e])
            key = (min(a, b), max(a, b))
            if tw < 0:
                if w.outside[t1]:
                    skipped.append(v)
                    continue
                new = w.replace(
                    [t1],
                    [(a, v, c), (v, b, c)],
                    inner_fixed={(min(a, v), max(a, v)): f, (min(v, b), max(v, b)): f},
                    outside_flags=[False, False],
                )
            else:
                t2 = tw // 3
                o1, o2 = bool(w.outside[t1]), bool(w.outside[t2])
                if o1 and o2:
                    skipped.append(v)
                    continue
                d = int(w.T[prev_halfedge(tw)])
                new = w.replace(
                    [t1, t2],
                    [(a, v, c), (v, b, c), (b, v, d), (v, a, d)],
                    inner_fixed={(min(a, v), max(a, v)): f, (min(v, b), max(v, b)): f},
                    outside_flags=[o1, o1, o2, o2],
                )
            if key in line_set:
                line_set.discard(key)
                line_set.add((min(a, v), max(a, v)))
                line_set.add((min(v, b), max(v, b)))
        for x in new:
            w.push(x)
        w.lawson()
        t = new[0] // 3
    return skipped
