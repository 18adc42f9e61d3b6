"""Repair's kernels in Python: what :mod:`delcheck.repair` runs on the numpy engine.

The same names, arguments, constants and results as the C kernels of
:mod:`delcheck._core` (``src/delcheck/_core.c``), statement for statement
where the order of the work decides the result (flips, insertion, walks);
tests/test_core_repair.py compares them array for array.

* :func:`lawson`: the flip loop, which also records what the statistics
  need (which edges are still input edges), and :func:`flip_stats`.
* :func:`rebuild`: the Delaunay triangulation of a point set by incremental
  insertion in a biased randomized Hilbert order (Bowyer-Watson with a ghost
  vertex for the outside of the hull), and :func:`rebuild_stats`, which
  puts it into the input's triangle slots.

Every predicate is an exact scalar predicate of :mod:`delcheck.predicates`,
so no kernel here is ever undecided: the ``UNDECIDED`` status codes only keep
the interface of the C kernels, which may return them. Hot loops work on
Python lists (indexing a list is several times faster than indexing an
array) and write their results back into the caller's arrays.
"""

from __future__ import annotations

import numpy as np

from .mesh import next_halfedge as _nx
from .mesh import prev_halfedge as _pv
from .predicates import incircle_scalar as _incircle
from .predicates import orient2d_scalar as _orient

UNDECIDED = 2  # an in-circle sign of the C check (never given by these kernels)

# ---------------------------------------------------------------------------
# Insertion order: Hilbert curve, in rounds (BRIO)

_HILBERT_BITS = 16
_FIRST_ROUND = 1024  # points of the coarsest round (about)

# The Hilbert curve by a state table: for state s and quadrant q = 2 * xbit + ybit,
# _H_DIGIT[4 * s + q] is the curve's digit and _H_NEXT[4 * s + q] the next state.
_H_DIGIT = np.array([0, 1, 3, 2, 0, 3, 1, 2, 2, 3, 1, 0, 2, 1, 3, 0], dtype=np.int64)
_H_NEXT = np.array([1, 0, 3, 0, 0, 2, 1, 1, 2, 1, 2, 3, 3, 3, 0, 2], dtype=np.int64)


def _hilbert_keys(px, py, ids, bits):
    """Hilbert curve index of each point ``ids[i]`` on a ``2**bits`` grid over their bounding box."""
    x = np.asarray(px, dtype=np.float64)[ids]
    y = np.asarray(py, dtype=np.float64)[ids]
    if len(x) == 0:
        return np.zeros(0, np.int64)
    xmin, xmax, ymin, ymax = x.min(), x.max(), y.min(), y.max()
    side = (1 << bits) - 1
    # Halve before subtracting: the extent of finite coordinates may overflow.
    wx = xmax * 0.5 - xmin * 0.5
    wy = ymax * 0.5 - ymin * 0.5
    wx = wx if wx > 0 else 1.0
    wy = wy if wy > 0 else 1.0
    gx = np.clip(((x * 0.5 - xmin * 0.5) / wx * side).astype(np.int64), 0, side)
    gy = np.clip(((y * 0.5 - ymin * 0.5) / wy * side).astype(np.int64), 0, side)
    d = np.zeros(len(x), np.int64)
    state = np.zeros(len(x), np.int64)
    for level in range(bits - 1, -1, -1):
        q = 4 * state + 2 * ((gx >> level) & 1) + ((gy >> level) & 1)
        d = (d << 2) | _H_DIGIT[q]
        state = _H_NEXT[q]
    return d


def insertion_order(px, py, ids):
    """``ids`` in a biased randomized insertion order (Amenta, Choi, Rote).

    Each point goes to a round by a fixed hash of its position in ``ids``
    (round ``r`` from the end holds about ``2**-(r+1)`` of the points); rounds
    are inserted coarsest first, each along a Hilbert curve. Deterministic.
    """
    ids = np.asarray(ids)
    k = ids.shape[0]
    keys = _hilbert_keys(px, py, ids, _HILBERT_BITS)
    rounds = 0
    while (_FIRST_ROUND << rounds) < k:
        rounds += 1
    with np.errstate(over="ignore"):  # (the hash multiplies modulo 2**64)
        h = np.arange(1, k + 1, dtype=np.uint64) * np.uint64(0x9E3779B97F4A7C15)
        h ^= h >> np.uint64(29)
        h *= np.uint64(0xBF58476D1CE4E5B9)
        h ^= h >> np.uint64(32)
    # trailing one bits (at most ``rounds``): 0 with probability 1/2, 1 with 1/4, ...
    r = np.zeros(k, np.int64)
    ones = np.ones(k, bool)
    for j in range(rounds):
        ones &= ((h >> np.uint64(j)) & np.uint64(1)) == np.uint64(1)
        r += ones
    keys |= (rounds - r) << (2 * _HILBERT_BITS)
    return ids[np.argsort(keys, kind="stable")]


# ---------------------------------------------------------------------------
# Incremental Delaunay triangulation


def _ghost_conflict(qx, qy, x, y, p):
    """Is ``p`` in conflict with the ghost triangle whose finite edge is ``x -> y``?

    The hull edge is ``y -> x``; ``p`` conflicts when it lies strictly outside
    it, or on it strictly between its endpoints. Returns 1 or 0.
    """
    o = _orient(qx[x], qy[x], qx[y], qy[y], qx[p], qy[p])
    if o > 0:
        return 1
    if o < 0:
        return 0
    if qx[x] != qx[y]:
        lo = min(qx[x], qx[y])
        hi = max(qx[x], qx[y])
        return 1 if lo < qx[p] < hi else 0
    lo = min(qy[x], qy[y])
    hi = max(qy[x], qy[y])
    return 1 if lo < qy[p] < hi else 0


BUILD_OK, BUILD_UNDECIDED, BUILD_COLLINEAR, BUILD_STUCK, BUILD_DUPLICATE, BUILD_CANCELLED = 0, 1, 2, 3, 4, 5


def _arrays(T, H, index, cap):
    """The build's lists as the C kernel's arrays: ``3 * cap`` entries of ``index``'s dtype (the rest zeros)."""
    out_t = np.zeros(3 * cap, index.dtype)
    out_h = np.zeros(3 * cap, index.dtype)
    out_t[: len(T)] = T
    out_h[: len(H)] = H
    return out_t, out_h


def delaunay_build(q, cancel, index):
    """Delaunay triangulation of the points ``q`` (shape (k, 2)), inserted in their order.

    Bowyer-Watson insertion: locate the point by a visibility walk from the
    last inserted point, collect the triangles whose circumcircle contains it
    strictly (its conflict region, a star-shaped polygon), and join its
    boundary to the point. The outside of the convex hull is covered by ghost
    triangles on vertex ``k``; a point conflicts with one when it lies strictly
    outside its hull edge or in the relative interior of that edge.

    ``index``: an empty integer array whose dtype the triangle arrays take.
    Returns ``(T, H, m, status, degenerate)``: ``T`` / ``H`` hold ``m``
    triangles (ghosts included, ``k`` as their vertex) and their twin
    half-edges; ``status`` is ``BUILD_OK``, ``BUILD_COLLINEAR`` (all points
    collinear, or the first two coincide), ``BUILD_STUCK`` (a walk did not
    terminate; never expected), ``BUILD_DUPLICATE`` (two points coincide) or
    ``BUILD_CANCELLED`` (``cancel[0]`` was set, checked every 4096 points).

    ``degenerate`` is True when some in-circle test was exactly 0. When it is
    False, no interior edge of the result is cocircular, so the result is the
    unique Delaunay triangulation of the points. (If the result has a
    degenerate Delaunay polygon, consider the moment its fourth vertex ``z``
    was inserted: the other three span a triangle of the Delaunay
    triangulation of the earlier points (their circle is empty and holds no
    fourth point), ``z`` is on that circle, so the triangle survives and
    borders the new triangle through ``z``: it was tested, and the test was 0.)
    """
    q = np.asarray(q, dtype=np.float64)
    k = q.shape[0]
    g = k  # the ghost vertex
    cap = 2 * k + 8
    if k < 3:
        return (*_arrays([], [], index, cap), 0, BUILD_COLLINEAR, False)
    qx = q[:, 0].tolist()
    qy = q[:, 1].tolist()
    qx.append(0.0)  # (the ghost's slot: never read as a point)
    qy.append(0.0)
    T = [0] * 12
    H = [0] * 12
    mark = [0] * 4
    start_tri = [0] * (k + 1)
    degenerate = False
    # The first point not collinear with points 0 and 1.
    third = -1
    o = 0
    for r in range(2, k):
        o = _orient(qx[0], qy[0], qx[1], qy[1], qx[r], qy[r])
        if o != 0:
            third = r
            break
    if third < 0:
        return (*_arrays([], [], index, cap), 0, BUILD_COLLINEAR, False)
    a, b, c = (0, 1, third) if o > 0 else (1, 0, third)
    # Triangle 0 = (a, b, c); ghost 1 + i for its edge i: (end, start, g).
    T[0] = a
    T[1] = b
    T[2] = c
    for i in range(3):
        u = T[i]
        v = T[_nx(i)]
        s = 3 * (1 + i)
        T[s] = v
        T[s + 1] = u
        T[s + 2] = g
        H[i] = s
        H[s] = i
    for i in range(3):
        # ghost of edge i holds u -> g at s + 1; the ghost of the previous edge
        # (ending at u) holds g -> u at its + 2.
        s = 3 * (1 + i)
        prev = 3 * (1 + (i + 2) % 3)
        H[s + 1] = prev + 2
        H[prev + 2] = s + 1
    m = 4
    start = 0
    stamp = 0
    if cancel[0] != 0:
        return (*_arrays(T, H, index, cap), m, BUILD_CANCELLED, degenerate)
    for p in range(2, k):
        if p == third:
            continue
        if (p & 4095) == 0 and cancel[0] != 0:
            return (*_arrays(T, H, index, cap), m, BUILD_CANCELLED, degenerate)
        pxr = qx[p]
        pyr = qy[p]
        # -- locate: a visibility walk through real triangles
        t = start
        came = -1
        steps = 0
        located = -1
        while located < 0:
            steps += 1
            if steps > 4 * m + 100:
                return (*_arrays(T, H, index, cap), m, BUILD_STUCK, degenerate)
            base = 3 * t
            moved = False
            for j in range(3):
                e = base + (j + steps) % 3
                if e == came:
                    continue
                u = T[e]
                v = T[_nx(e)]
                if _orient(qx[u], qy[u], qx[v], qy[v], pxr, pyr) < 0:
                    tw = H[e]
                    t = tw // 3
                    came = tw
                    moved = True
                    break
            if not moved:
                located = t
                for j in range(3):
                    u = T[3 * t + j]
                    if qx[u] == pxr and qy[u] == pyr:
                        return (*_arrays(T, H, index, cap), m, BUILD_DUPLICATE, degenerate)
            elif T[3 * t] == g or T[3 * t + 1] == g or T[3 * t + 2] == g:
                located = t  # stepped over the hull: p is outside, in conflict with this ghost
        # -- the conflict region, by a search from the located triangle
        stamp += 1
        mark[located] = stamp
        stack = [located]
        cavity = []
        bu = []
        bv = []
        btw = []
        while stack:
            t = stack.pop()
            cavity.append(t)
            for e in range(3 * t, 3 * t + 3):
                tw = H[e]
                w = tw // 3
                mk = mark[w]
                if mk == stamp:
                    continue
                inside = 0
                if mk != -stamp:
                    x0 = T[3 * w]
                    x1 = T[3 * w + 1]
                    x2 = T[3 * w + 2]
                    if x2 == g:
                        inside = _ghost_conflict(qx, qy, x0, x1, p)
                    elif x0 == g:
                        inside = _ghost_conflict(qx, qy, x1, x2, p)
                    elif x1 == g:
                        inside = _ghost_conflict(qx, qy, x2, x0, p)
                    else:
                        inside = _incircle(qx[x0], qy[x0], qx[x1], qy[x1], qx[x2], qy[x2], pxr, pyr)
                        if inside == 0:
                            degenerate = True
                if inside > 0:
                    mark[w] = stamp
                    stack.append(w)
                else:
                    mark[w] = -stamp
                    bu.append(T[e])
                    bv.append(T[_nx(e)])
                    btw.append(tw)
        # -- join the boundary of the region to p: nb = nc + 2 new triangles
        if m + 2 > cap:
            return (*_arrays(T, H, index, cap), m, BUILD_STUCK, degenerate)
        nc = len(cavity)
        slots = [cavity[i] if i < nc else m + (i - nc) for i in range(len(bu))]
        grow = 3 * (max(slots) + 1) - len(T)
        if grow > 0:
            T.extend([0] * grow)
            H.extend([0] * grow)
            mark.extend([0] * (grow // 3))
        for i, s in enumerate(slots):
            mark[s] = 0
            base = 3 * s
            u = bu[i]
            T[base] = u
            T[base + 1] = bv[i]
            T[base + 2] = p
            tw = btw[i]
            H[base] = tw
            H[tw] = base
            start_tri[u] = base
        m += 2
        for i, s in enumerate(slots):
            base = 3 * s
            f = start_tri[bv[i]]
            H[base + 1] = f + 2
            H[f + 2] = base + 1
            if bu[i] != g and bv[i] != g:
                start = s
    return (*_arrays(T, H, index, cap), m, BUILD_OK, degenerate)


def rebuild(px, py, ids, cancel, index):
    """The Delaunay triangulation of the distinct points ``ids`` (see :func:`delaunay_build`).

    Returns ``(T, H, m, order, q, status, degenerate)``: the raw result of
    :func:`delaunay_build` on the points in :func:`insertion_order` (``order``
    maps its vertex ids, the insertion ranks, to the original ones; ``q`` holds
    their coordinates; ``index`` the dtype of ``T`` / ``H``); see
    :func:`finish` and :func:`reconcile`.
    """
    order = insertion_order(px, py, ids)
    q = np.empty((order.shape[0], 2))
    q[:, 0] = np.asarray(px, dtype=np.float64)[order]
    q[:, 1] = np.asarray(py, dtype=np.float64)[order]
    T, H, m, status, degenerate = delaunay_build(q, cancel, index)
    return T, H, m, order, q, status, degenerate


def finish(T, H, m, order, n):
    """The triangles of a :func:`rebuild` result in the original ids, and their edges.

    Returns ``(triangles, edge_keys)``: counter-clockwise triangles, shape
    (m', 3), ghosts dropped; the key ``min * n + max`` of each edge, once.
    """
    m, n = int(m), int(n)
    order = np.asarray(order, dtype=np.int64)
    k = order.shape[0]
    t3 = np.asarray(T[: 3 * m], dtype=np.int64).reshape(m, 3)
    ghost = (t3 == k).any(axis=1)
    tri = order[t3[~ghost]]
    keys = np.zeros((m, 3), np.int64)
    has = np.zeros((m, 3), bool)
    for j in range(3):
        u, v = tri[:, j], tri[:, (j + 1) % 3]
        keys[~ghost, j] = u * n + v
        has[~ghost, j] = u < v
    # A ghost (x, y, k): its hull edge's real half-edge y -> x gave the key
    # when order[y] < order[x]; give it here otherwise.
    g = t3[ghost]
    a, b, c = g[:, 0], g[:, 1], g[:, 2]
    x = np.where(a == k, b, np.where(b == k, c, a))
    y = np.where(a == k, c, np.where(b == k, a, b))
    ox, oy = order[x], order[y]
    keys[ghost, 0] = ox * n + oy
    has[ghost, 0] = ox < oy
    return tri, keys[has]


def reconcile(T, H, m, q, us, vs):
    """Bring the edges ``(us[i], vs[i])`` (insertion ranks) into a degenerate :func:`rebuild` result.

    An edge that is a Delaunay edge of the points but not in the
    triangulation is a chord of one of its cocircular polygons: every edge
    it crosses is cocircular with its quadrilateral. Each such edge is made
    by flipping, from ``us[i]``, the edge its wedge crosses, while that edge
    is cocircular with its quadrilateral (the four points are then in convex
    position, and both diagonals are Delaunay: the triangulation stays a
    Delaunay triangulation). An edge that meets a non-cocircular crossing is
    not a Delaunay edge and is left out. An edge made earlier is never
    flipped again: the edges given do not cross (they are edges of one
    triangulation).

    Each search starts from the endpoint of lower degree. Returns ``(status,
    flips)``: status ``BUILD_OK``, or ``BUILD_STUCK`` when the searches around
    vertices took more than ``64 * m`` steps in all (vertices of huge
    degree); the caller then uses its slower path.
    """
    m = int(m)
    q = np.asarray(q, dtype=np.float64)
    k = q.shape[0]
    g = k
    qx = q[:, 0].tolist()
    qy = q[:, 1].tolist()
    t_list = T[: 3 * m].tolist()
    h_list = H[: 3 * m].tolist()
    vh = [-1] * (k + 1)  # a half-edge leaving each vertex
    degree = [0] * (k + 1)
    for e, v in enumerate(t_list):
        vh[v] = e
        degree[v] += 1
    budget = 64 * m
    flips = 0
    status = BUILD_OK
    for u, v in zip(np.asarray(us).tolist(), np.asarray(vs).tolist()):
        if degree[v] < degree[u]:
            u, v = v, u
        while True:
            # the triangle (u, a, b) around u whose wedge holds the direction to v
            e0 = vh[u]
            e = e0
            found = -1
            present = False
            for _ in range(3 * m):
                a = t_list[_nx(e)]
                b = t_list[_pv(e)]
                if a == v or b == v:
                    present = True
                    break
                if a != g and b != g:
                    o1 = _orient(qx[u], qy[u], qx[a], qy[a], qx[v], qy[v])
                    o2 = _orient(qx[u], qy[u], qx[b], qy[b], qx[v], qy[v])
                    if o1 > 0 and o2 < 0:
                        found = e
                        break
                e = h_list[_pv(e)]  # u -> b: the next triangle counterclockwise
                budget -= 1
                if e == e0 or budget < 0:
                    break
            if budget < 0:
                status = BUILD_STUCK
                break
            if present or found < 0:
                break
            x = _nx(found)  # a -> b, crossed by u -> v
            tw = h_list[x]
            c = t_list[_pv(tw)]
            if c == g:
                break
            a = t_list[x]
            b = t_list[_nx(x)]
            if _incircle(qx[u], qy[u], qx[a], qy[a], qx[b], qy[b], qx[c], qy[c]) != 0:
                break  # a strictly Delaunay edge in the way: u - v is not a Delaunay edge
            # flip a - b into u - c: triangles (c, b, u) in x's slot, (u, a, c) in tw's
            al = _nx(x)
            ar = _pv(x)
            br = _nx(tw)
            bl = _pv(tw)
            t_list[x] = c
            t_list[tw] = u
            hbl = h_list[bl]
            har = h_list[ar]
            h_list[x] = hbl
            h_list[hbl] = x
            h_list[tw] = har
            h_list[har] = tw
            h_list[ar] = bl
            h_list[bl] = ar
            vh[a] = br
            vh[b] = al
            vh[u] = ar
            vh[c] = bl
            degree[a] -= 1
            degree[b] -= 1
            degree[u] += 1
            degree[c] += 1
            flips += 1
            if c == v:
                break
        if status != BUILD_OK:
            break
    T[: 3 * m] = t_list
    H[: 3 * m] = h_list
    return status, flips


def sorted_difference(a, b):
    """The values of the sorted, duplicate-free ``a`` that are not in the sorted ``b``."""
    a = np.asarray(a)
    return a[~np.isin(a, b)]


# ---------------------------------------------------------------------------
# The Lawson flip loop, with the bookkeeping for the statistics

# ctl slots of :func:`lawson`
SP, FLIPS, NREMOVED, SEED, M3, LIMIT, SP0, STATUS, LOWWATER, PROBE, TRACK = range(11)
CTL_SIZE = 11
SEED_NONE, SEED_ALL, SEED_SIGNS = 0, 1, 2
DONE, OVER_LIMIT = 0, 1


def _push(stack, sp, instack, H, fixed, e):
    """Push half-edge ``e`` unless it is a boundary/fixed edge or already queued."""
    t = H[e]
    if t < 0 or fixed[e] != 0:
        return sp
    if instack[e] != 0 or instack[t] != 0:
        return sp
    instack[e] = 1
    stack[sp] = e
    return sp + 1


def _flip(T, H, fixed, made, stack, sp, instack, e, removed, n, track):
    """Flip the interior edge ``e`` and push the four outer edges of its quad.

    Triangle ``(a, b, c)`` holds ``e = a -> b`` and its twin's triangle
    ``(b, a, d)``; afterwards they are ``(d, b, c)`` and ``(c, a, d)`` in the
    same slots, with the new diagonal ``c - d``. ``made`` (1: the edge in this
    slot was made by a flip, 0: it is an input edge) moves with the edges; the
    new diagonal gets 1. With ``track``, a removed input edge is appended to
    the list ``removed`` (key ``min * n + max``). Returns ``sp``.

    The arrays are lists here (see :func:`lawson`), ``stack`` one whose length
    may be below ``sp``.
    """
    tw = H[e]
    al = _nx(e)
    ar = _pv(e)
    br = _nx(tw)
    bl = _pv(tw)
    if track and made[e] == 0:
        a = T[e]
        b = T[al]
        removed.append(min(a, b) * n + max(a, b))
    T[e] = T[bl]
    T[tw] = T[ar]
    hbl = H[bl]
    har = H[ar]
    H[e] = hbl
    if hbl >= 0:
        H[hbl] = e
    H[tw] = har
    if har >= 0:
        H[har] = tw
    fixed[e] = fixed[bl]
    fixed[tw] = fixed[ar]
    made[e] = made[bl]
    made[tw] = made[ar]
    H[ar] = bl
    H[bl] = ar
    fixed[ar] = 0
    fixed[bl] = 0
    made[ar] = 1
    made[bl] = 1
    for x in (e, al, tw, br):
        t = H[x]
        if t >= 0 and fixed[x] == 0 and instack[x] == 0 and instack[t] == 0:
            instack[x] = 1
            stack[sp] = x
            sp += 1
    return sp


def lawson(T, H, fixed, made, xy, stack, instack, ctl, signs, removed, res_e, res_quad, res_sign, pend_e, pend_quad):
    """The Lawson flip loop over the flat arrays; returns the number of pending edges (always 0 here).

    ``xy``: the points, shape (n, 2).

    ``ctl`` (int64, :data:`CTL_SIZE`) carries the state between calls: the
    stack size ``SP``, ``FLIPS`` and ``NREMOVED`` so far (see :func:`_flip`
    for ``made`` and ``removed``, recorded when ``TRACK`` is set). ``SEED`` first
    fills the stack (then is reset): ``SEED_ALL`` every interior non-fixed
    edge by its smaller half-edge id, ascending, ``SEED_SIGNS`` only those
    whose ``signs`` (the check's in-circle signs, by smaller half-edge) are
    1 or ``UNDECIDED``, the others being locally Delaunay already; ``M3`` is
    the number of half-edges.

    Half-edges are popped and flipped when their quad fails the exact
    in-circle test strictly, so cocircular edges are never flipped. The C
    kernel hands the edges it cannot decide to the caller in ``pend_e`` /
    ``pend_quad``, which passes their signs back as ``res_e`` / ``res_quad``
    / ``res_sign``: one whose quad is unchanged is flipped when its sign is
    > 0, one whose quad changed is queued again. These kernels decide every
    edge; they take such results all the same. The loop runs while the stack
    is not empty (and ``pend_e`` has room, as in C).

    With ``LIMIT`` >= 0 the loop stops early with ``STATUS = OVER_LIMIT``
    when it has done more flips than that, or when, once ``PROBE`` (1% or
    1000) of the ``SP0`` edges queued by the seeding are settled, the flips
    so far extrapolate to more (the caller may then rebuild instead, or
    clear ``LIMIT`` and call again to go on).
    """
    xy = np.asarray(xy, dtype=np.float64)
    n = xy.shape[0]
    px = xy[:, 0].tolist()
    py = xy[:, 1].tolist()
    tl, hl, fl, ml, sl, il = (a.tolist() for a in (T, H, fixed, made, stack, instack))
    sp = int(ctl[SP])
    flips = int(ctl[FLIPS])
    nrem = int(ctl[NREMOVED])
    track = int(ctl[TRACK]) != 0
    new_removed: list[int] = []
    if ctl[SEED] != SEED_NONE:
        mode = int(ctl[SEED])
        ctl[SEED] = SEED_NONE
        sg = signs.tolist() if mode != SEED_ALL else None
        sp = 0
        for e in range(int(ctl[M3])):
            t = hl[e]
            if t > e and fl[e] == 0 and fl[t] == 0 and (sg is None or sg[e] == 1 or sg[e] == UNDECIDED):
                sl[sp] = e
                il[e] = 1
                sp += 1
            elif il[e] != 0:
                il[e] = 0
        ctl[SP0] = sp
        ctl[LOWWATER] = sp
        ctl[PROBE] = max(1000, sp // 100)
    for k in range(res_e.shape[0]):
        e = int(res_e[k])
        tw = hl[e]
        if tw < 0 or fl[e] != 0:
            continue
        a, b, c, d = (int(v) for v in res_quad[k])
        if tl[e] != a or tl[_nx(e)] != b or tl[_pv(e)] != c or tl[_pv(tw)] != d:
            sp = _push(sl, sp, il, hl, fl, e)
            continue
        if res_sign[k] > 0:
            sp = _flip(tl, hl, fl, ml, sl, sp, il, e, new_removed, n, track)
            flips += 1
    limit = int(ctl[LIMIT])
    sp0 = int(ctl[SP0])
    lowwater = int(ctl[LOWWATER])
    probe = int(ctl[PROBE])
    status = DONE
    if pend_e.shape[0] > 0:
        while sp > 0:
            if limit >= 0:
                if flips > limit:
                    status = OVER_LIMIT
                    break
                if sp < lowwater:
                    lowwater = sp
                    if probe > 0 and sp0 - lowwater >= probe:
                        probe = 0
                        if flips * sp0 > limit * (sp0 - lowwater):
                            status = OVER_LIMIT
                            break
            sp -= 1
            e = sl[sp]
            il[e] = 0
            tw = hl[e]
            if tw < 0 or fl[e] != 0:
                continue
            a = tl[e]
            b = tl[_nx(e)]
            c = tl[_pv(e)]
            d = tl[_pv(tw)]
            if _incircle(px[c], py[c], px[a], py[a], px[b], py[b], px[d], py[d]) > 0:
                sp = _flip(tl, hl, fl, ml, sl, sp, il, e, new_removed, n, track)
                flips += 1
    for arr, values in ((T, tl), (H, hl), (fixed, fl), (made, ml), (stack, sl), (instack, il)):
        arr[:] = values
    removed[nrem : nrem + len(new_removed)] = new_removed
    ctl[SP] = sp
    ctl[FLIPS] = flips
    ctl[NREMOVED] = nrem + len(new_removed)
    ctl[STATUS] = status
    ctl[LOWWATER] = lowwater
    ctl[PROBE] = probe
    return 0


def lawson_region(T, H, fixed, made, xy, stack, instack, signs, removed, deferred, lo, hi, track, limit, out):
    """The Lawson loop confined to triangles ``lo..hi-1``: a part of :func:`lawson`'s first pass.

    Parts with disjoint ranges may run at the same time, each in a thread:
    a part reads and writes only the entries of its own half-edges
    ``e0 = 3 lo .. e1 = 3 hi`` (a twin's id is read, never what it points
    to outside). So it flips an edge only when both its triangles and the
    triangles across its quad's four outer edges are its own, and hands
    every other edge it meets to the caller in ``deferred[e0:]`` (with
    ``instack`` 2: not queued again here). Its result is then the same
    whatever else runs, and the same with the parts one after the other.

    Seeds like ``SEED_SIGNS``: the edges whose ``signs`` are 1 or
    ``UNDECIDED``, by smaller half-edge. Its stack is ``stack[e0:e1]`` (each
    edge at most once there). Input edges it removes (with ``track``, see
    :func:`_flip`) go to ``removed``, of this part alone. With ``limit`` >=
    0, it stops as :func:`lawson` does (``PROBE`` on its own seeds), and
    defers what its stack still holds.

    ``out`` (int64, 4) receives the flips, the end of ``deferred``, the
    number of ``removed`` entries and the status (``DONE`` or ``OVER_LIMIT``).
    """
    xy = np.asarray(xy, dtype=np.float64)
    n = xy.shape[0]
    px = xy[:, 0].tolist()
    py = xy[:, 1].tolist()
    lo, hi, limit, track = int(lo), int(hi), int(limit), int(track) != 0
    e0, e1 = 3 * lo, 3 * hi
    # Lists of the whole arrays (ids index them), of which only [e0:e1] is read and written back.
    tl, hl, fl, ml, sl, il = (a.tolist() for a in (T, H, fixed, made, stack, instack))
    sg = signs.tolist()
    dl: list[int] = []
    new_removed: list[int] = []
    sp = e0
    for e in range(e0, e1):
        if il[e] != 0:
            il[e] = 0
        t = hl[e]
        if t > e and fl[e] == 0 and (sg[e] == 1 or sg[e] == UNDECIDED):
            if t >= e1:  # (its fixed flag is another part's)
                il[e] = 2
                dl.append(e)
            elif fl[t] == 0:
                il[e] = 1
                sl[sp] = e
                sp += 1
    sp0 = sp - e0
    lowwater = sp
    probe = max(1000, sp0 // 100)
    flips = 0
    status = DONE
    while sp > e0:
        if limit >= 0:
            if flips > limit:
                status = OVER_LIMIT
                break
            if sp < lowwater:
                lowwater = sp
                if probe > 0 and sp0 - (lowwater - e0) >= probe:
                    probe = 0
                    if flips * sp0 > limit * (sp0 - (lowwater - e0)):
                        status = OVER_LIMIT
                        break
        sp -= 1
        e = sl[sp]
        il[e] = 0
        tw = hl[e]
        if tw < 0 or fl[e] != 0:
            continue
        if not (e0 <= tw < e1):
            il[e] = 2
            dl.append(e)
            continue
        a = tl[e]
        ne, pe, nt, pt = _nx(e), _pv(e), _nx(tw), _pv(tw)
        b = tl[ne]
        c = tl[pe]
        d = tl[pt]
        if _incircle(px[c], py[c], px[a], py[a], px[b], py[b], px[d], py[d]) <= 0:
            continue
        if not all(h < 0 or e0 <= h < e1 for h in (hl[ne], hl[pe], hl[nt], hl[pt])):
            il[e] = 2
            dl.append(e)
            continue
        sp = _flip(tl, hl, fl, ml, sl, sp, il, e, new_removed, n, track)
        flips += 1
    while sp > e0:  # stopped early: the rest goes to the caller
        sp -= 1
        e = sl[sp]
        il[e] = 2
        dl.append(e)
    for arr, values in ((T, tl), (H, hl), (fixed, fl), (made, ml), (stack, sl), (instack, il)):
        arr[e0:e1] = values[e0:e1]
    deferred[e0 : e0 + len(dl)] = dl
    removed[: len(new_removed)] = new_removed
    out[0] = flips
    out[1] = e0 + len(dl)
    out[2] = len(new_removed)
    out[3] = status


def seed_deferred(stack, instack, ctl, deferred, bounds):
    """Queue the edges the parts of :func:`lawson_region` deferred, part by part, for :func:`lawson`.

    ``bounds`` (int64, (parts, 2)): each part's ``deferred[start:end]``.
    Sets ``SP`` as seeding does, with no probe (only ``LIMIT`` applies from
    here); every ``instack`` 2 becomes 1.
    """
    edges = np.concatenate(
        [np.asarray(deferred[s:e]) for s, e in np.asarray(bounds).tolist()] + [np.zeros(0, np.int64)]
    )
    sp = len(edges)
    instack[edges] = 1
    stack[:sp] = edges
    ctl[SP] = sp
    ctl[SEED] = SEED_NONE
    ctl[SP0] = sp
    ctl[LOWWATER] = sp
    ctl[PROBE] = 0  # the parts probed their own seeds; the flips so far are theirs


# ---------------------------------------------------------------------------
# Statistics

_BITMAP_BITS = 24  # the C kernels' prefilter in front of their hash tables: shared_candidates' result depends on it


def _bit_slots(keys):
    """The bitmap bit of each key (the C kernels' hash)."""
    with np.errstate(over="ignore"):
        h = np.asarray(keys, dtype=np.int64).astype(np.uint64) * np.uint64(0x9E3779B97F4A7C15)
    return ((h >> np.uint64(20)) & np.uint64((1 << _BITMAP_BITS) - 1)).astype(np.int64)


def _sorted_rows(tris):
    """Each row of ``tris`` as a sorted tuple: the key of its vertex set."""
    return [tuple(r) for r in np.sort(np.asarray(tris, dtype=np.int64).reshape(-1, 3), axis=1).tolist()]


def _first_row_by_set(tris, use):
    """The smallest row ``s`` with ``use[s]`` of each vertex set of ``tris``."""
    table: dict[tuple, int] = {}
    rows = _sorted_rows(tris)
    for s in np.flatnonzero(use).tolist():
        table.setdefault(rows[s], s)
    return table


def _same_vertex_sets(T3, tris_in):
    """Per row of ``tris_in``: does row ``s`` of ``T3`` (if any) have the same vertex set?"""
    k = min(len(T3), len(tris_in))
    same = np.zeros(len(tris_in), bool)
    a, x = T3[:k], tris_in[:k]
    same[:k] = ((a[:, :, None] == x[:, None, :]).any(axis=2)).all(axis=1)
    return same


def flip_stats(T, H, made, m, tris_in, removed, nremoved, n, inp, src):
    """``source_triangles`` and ``edges_changed`` after flips only (input triangles kept their slots).

    An edge of the result is an input edge when its slot's ``made`` flag is
    0, or when it is among the input edges a flip removed (it was flipped
    back later). ``inp``: uint8 scratch of ``3 * m``; ``src`` (int64, ``m``)
    receives ``source_triangles``. Returns ``edges_changed``. A slot holding its input triangle's vertex set is
    its own source; any other triangle whose three edges are input edges is
    an input triangle too (three input edges around an empty triangle bound
    an input triangle), looked up among the changed input triangles.
    """
    m, n, nremoved = int(m), int(n), int(nremoved)
    t = np.asarray(T[: 3 * m], dtype=np.int64)
    h = np.asarray(H[: 3 * m], dtype=np.int64)
    e = np.arange(3 * m)
    own = (h < 0) | (h > e)  # the half-edge that stands for its edge
    v = 1 - np.asarray(made[: 3 * m], dtype=np.int64)
    if nremoved > 0:
        nxt = _nx(e)
        keys = np.minimum(t, t[nxt]) * n + np.maximum(t, t[nxt])
        back = own & (v == 0)
        back[back] = np.isin(keys[back], np.asarray(removed[:nremoved]))
        v[back] = 1
    changed_edges = int(np.count_nonzero(own & (v == 0)))
    inp[e[own]] = v[own]
    tw = h[own]
    inp[tw[tw >= 0]] = v[own][tw >= 0]
    tris_in = np.asarray(tris_in, dtype=np.int64).reshape(-1, 3)
    T3 = t.reshape(m, 3)
    same = _same_vertex_sets(T3, tris_in)
    s = np.arange(m)
    mine = np.zeros(m, bool)
    mine[: min(m, len(tris_in))] = same[:m]
    all_input = np.asarray(inp[: 3 * m]).reshape(m, 3).all(axis=1)
    src[:m] = np.where(mine, s, np.where(all_input, -2, -1))
    candidates = np.flatnonzero(src[:m] == -2)
    if len(candidates):
        table = _first_row_by_set(tris_in, ~same)
        rows = _sorted_rows(T3[candidates])
        src[candidates] = [table.get(r, -1) for r in rows]
    return changed_edges


def edge_flags(h_in, signs):
    """Per input triangle, what :func:`rebuild_stats` needs of its twins (before flips change them).

    Bit ``j``: edge ``j`` fails (in-circle sign 1); bit ``3 + j``: half-edge
    ``j`` stands for its edge (it is the larger of the two, or the only one).
    """
    h = np.asarray(h_in, dtype=np.int64)
    m = h.shape[0] // 3
    h = h[: 3 * m]
    e = np.arange(3 * m)
    signs = np.asarray(signs)
    fails = (h >= 0) & (signs[np.where(h >= 0, np.minimum(e, h), 0)] == 1)
    larger = h < e
    bits = (fails.reshape(m, 3) * np.array([1, 2, 4])).sum(axis=1) + (larger.reshape(m, 3) * np.array([8, 16, 32])).sum(
        axis=1
    )
    return bits.astype(np.uint8)


def rebuild_stats(tri, tris_in, flags, out, src):
    """Place a rebuilt triangulation in the input's slots.

    ``tri``: the Delaunay triangulation (as from :func:`rebuild`), with as
    many triangles as the input ``tris_in`` (CCW, the same points and hull);
    ``flags`` from :func:`edge_flags`. An input edge whose in-circle sign is
    1 is in no Delaunay triangulation, nor is an input triangle with such an
    edge; each rebuilt triangle found among the other input triangles goes
    to that slot with the input's vertex order. The other rebuilt triangles
    fill the free slots in order.

    Fills ``out`` (the triangles, (m, 3)) and ``src`` (``source_triangles``,
    (m,)).
    """
    tris_in = np.asarray(tris_in, dtype=np.int64).reshape(-1, 3)
    tri = np.asarray(tri, dtype=np.int64).reshape(-1, 3)
    table = _first_row_by_set(tris_in, (np.asarray(flags) & 7) == 0)
    found = np.array([table.get(r, -1) for r in _sorted_rows(tri)], dtype=np.int64)
    src[:] = -1
    kept = found[found >= 0]
    out[kept] = tris_in[kept]
    src[kept] = kept
    new = tri[found < 0]
    out[np.flatnonzero(np.asarray(src) < 0)[: len(new)]] = new


def input_edge_keys(tris_in, flags, n, ikeys):
    """Into ``ikeys`` (room for ``3 * m``), the keys ``min * n + max`` of the input edges that
    may be Delaunay (those that do not fail; see :func:`edge_flags`), each once; returns their number."""
    tris_in = np.asarray(tris_in, dtype=np.int64).reshape(-1, 3)
    f = np.asarray(flags, dtype=np.int64)[:, None]
    j = np.arange(3)
    use = (((f >> (3 + j)) & 1) == 1) & (((f >> j) & 1) == 0)
    a, b = tris_in, tris_in[:, [1, 2, 0]]
    keys = (np.minimum(a, b) * int(n) + np.maximum(a, b))[use]
    ikeys[: len(keys)] = keys
    return len(keys)


def shared_candidates(a, b):
    """Drop from the duplicate-free arrays ``a`` and ``b`` values the other surely lacks.

    Two bitmap passes (``b`` against a bitmap of ``a``, then ``a`` against
    one of what is left of ``b``) compact the survivors to the front of each
    array; returns their numbers ``(na, nb)``. Every value the two share
    survives.
    """
    bits = np.zeros(1 << _BITMAP_BITS, bool)
    bits[_bit_slots(a)] = True
    keep_b = np.asarray(b)[bits[_bit_slots(b)]]
    nb = len(keep_b)
    b[:nb] = keep_b
    # The second pass hashes differently: the survivors of ``b`` all share
    # bits of the first kind with ``a``.
    salt = np.int64(0x5BD1E9955BD1E995)
    bits[:] = False
    bits[_bit_slots(keep_b ^ salt)] = True
    keep_a = np.asarray(a)[bits[_bit_slots(np.asarray(a) ^ salt)]]
    na = len(keep_a)
    a[:na] = keep_a
    return na, nb


def count_common(a, b):
    """How many values two sorted, duplicate-free arrays share."""
    return int(np.isin(a, b, assume_unique=True).sum())


# ---------------------------------------------------------------------------
# The self-check of a result that flips alone made (see repair._check_flipped)

CHECK_OK = 0
CHECK_WRONG = 1  # something is certainly wrong with the result
CHECK_UNSURE = 2  # a predicate the C kernel could not decide (never here)


def check_flipped(xy, T, H, T_ref, signs_ref, used, changed):
    """Exact check of triangles ``T`` with claimed twins ``H`` against a validated reference.

    ``T_ref`` (flat, ``3 m``): a valid triangulation of the same points, every
    triangle strictly counter-clockwise, and ``signs_ref`` its exact in-circle
    signs by smaller half-edge (as :func:`delcheck._fastcheck.check_arrays`
    gives them). ``T`` (flat, ``3 m``) is the result to check and ``H`` its
    twins as the flips left them, which are not trusted: every twin is
    verified (``H[H[e]] == e``, endpoints reversed). A slot whose row is
    exactly the reference's is unchanged: strictly counter-clockwise
    already; any other is tested. An edge between two unchanged slots is the
    reference's edge with the same opposite vertices (the reference has one
    triangle on each side of an edge), so its reference sign stands unless it
    was failing or undecided; every other interior edge is tested.

    ``used`` (uint8, ``n``, zeroed) and ``changed`` (uint8, ``m``) are scratch,
    written as far as the check went. Returns ``(status, boundary half-edges,
    cocircular edges)``, ``status`` :data:`CHECK_OK` or :data:`CHECK_WRONG` (a
    vertex id out of range, a triangle not strictly counter-clockwise, a twin
    that is not one, a failing edge, an unused point).
    """
    xy = np.asarray(xy, dtype=np.float64)
    n = xy.shape[0]
    m3 = T.shape[0]
    if H.shape[0] != m3 or T_ref.shape[0] != m3 or signs_ref.shape[0] != m3 or m3 % 3 != 0:
        return CHECK_WRONG, 0, 0
    px = xy[:, 0].tolist()
    py = xy[:, 1].tolist()
    tl, hl, rl = T.tolist(), H.tolist(), T_ref.tolist()
    m = m3 // 3
    ul = [0] * n
    cl = [0] * m

    def wrong(rows_done):
        used[:] = np.maximum(np.asarray(used), np.array(ul, dtype=np.uint8))
        changed[:rows_done] = cl[:rows_done]
        return CHECK_WRONG, 0, 0

    for t in range(m):
        a, b, c = tl[3 * t], tl[3 * t + 1], tl[3 * t + 2]
        if a < 0 or a >= n or b < 0 or b >= n or c < 0 or c >= n:
            return wrong(t)
        ul[a] = 1
        ul[b] = 1
        ul[c] = 1
        if a == rl[3 * t] and b == rl[3 * t + 1] and c == rl[3 * t + 2]:
            continue
        cl[t] = 1
        if _orient(px[a], py[a], px[b], py[b], px[c], py[c]) != 1:
            return wrong(t + 1)
    used[:] = np.maximum(np.asarray(used), np.array(ul, dtype=np.uint8))
    changed[:m] = cl
    if not np.asarray(used)[:n].all():
        return CHECK_WRONG, 0, 0
    sl = signs_ref.tolist()
    boundary = 0
    cocircular = 0
    for e in range(m3):
        f = hl[e]
        if f < 0:
            if f != -1:
                return CHECK_WRONG, 0, 0
            boundary += 1
            continue
        if f >= m3 or hl[f] != e or tl[e] != tl[_nx(f)] or tl[_nx(e)] != tl[f]:
            return CHECK_WRONG, 0, 0
        if f < e:
            continue
        if cl[e // 3] == 0 and cl[f // 3] == 0:
            s = sl[e]
            if s == 0:
                cocircular += 1
                continue
            if s == -1:
                continue
        a, b, c, d = tl[e], tl[_nx(e)], tl[_pv(e)], tl[_pv(f)]
        s = _incircle(px[a], py[a], px[b], py[b], px[c], py[c], px[d], py[d])
        if s == 0:
            cocircular += 1
        elif s > 0:
            return CHECK_WRONG, 0, 0
    return CHECK_OK, boundary, cocircular


# ---------------------------------------------------------------------------
# Point location and the sweep build (repair._insert, repair._build)


def walk(T, H, px, py, t, qx, qy, seed, max_steps):
    """Locate ``q`` by a stochastic visibility walk from triangle ``t``.

    Returns ``(status, halfedge, seed)``: status 0 inside triangle
    ``halfedge // 3``; 1 on the interior of half-edge ``halfedge``; 2 right of
    the boundary half-edge ``halfedge`` (outside); 3 a predicate was undecided
    (never here); 4 the step limit was hit; 5 on a vertex.
    """
    t, seed, qx, qy = int(t), int(seed), float(qx), float(qy)
    came = -1
    for _ in range(int(max_steps)):
        base = 3 * t
        seed = (seed * 1103515245 + 12345) & 0x7FFFFFFF
        r = (seed >> 16) % 3
        moved = False
        zeros = 0
        zero_e = -1
        for k in range(3):
            e = base + (r + k) % 3
            if e == came:
                continue
            a = int(T[e])
            b = int(T[_nx(e)])
            o = _orient(float(px[a]), float(py[a]), float(px[b]), float(py[b]), qx, qy)
            if o < 0:
                tw = int(H[e])
                if tw < 0:
                    return 2, e, seed
                came = tw
                t = tw // 3
                moved = True
                break
            if o == 0:
                zeros += 1
                zero_e = e
        if not moved:
            if zeros == 0:
                return 0, base, seed
            if zeros == 1:
                return 1, zero_e, seed
            return 5, zero_e, seed
    return 4, -1, seed


def sweep(order, px, py, T, H):
    """x-sorted sweep triangulation of the points ``order`` (lexicographically sorted).

    Each point is joined to every hull edge it sees strictly. Returns the
    number of triangles, or -2 when all points are collinear (-1, an
    undecided orientation, is the C kernel's alone).
    """
    order = np.asarray(order).tolist()
    n = len(order)
    xs = np.asarray(px, dtype=np.float64).tolist()
    ys = np.asarray(py, dtype=np.float64).tolist()
    nv = len(xs)
    hnext = [-1] * nv
    hprev = [-1] * nv
    hedge = [-1] * nv  # boundary half-edge v -> hnext[v]
    tw_list: dict[int, int] = {}  # the entries of T and H written, by index
    t_list: dict[int, int] = {}
    a0 = order[0]
    a1 = order[1]
    k = 2
    o = 0
    while k < n:
        o = _orient(xs[a0], ys[a0], xs[a1], ys[a1], xs[order[k]], ys[order[k]])
        if o != 0:
            break
        k += 1
    if k == n:
        return -2
    apex = order[k]
    m = 0
    # Fan from the apex over the collinear chain order[0..k-1].
    for i in range(k - 1):
        u = order[i]
        v = order[i + 1]
        if o > 0:
            t_list[3 * m] = u
            t_list[3 * m + 1] = v
        else:
            t_list[3 * m] = v
            t_list[3 * m + 1] = u
        t_list[3 * m + 2] = apex
        m += 1
    # Twins between consecutive fan triangles and the hull links.
    for i in range(k - 1):
        base = 3 * i
        # half-edges: base: chain edge, base+1: second -> apex, base+2: apex -> first
        if i + 1 < k - 1:
            nb = 3 * (i + 1)
            if o > 0:
                # (u, v, apex): v -> apex at base+1; next triangle (v, w, apex): apex -> v at nb+2
                tw_list[base + 1] = nb + 2
                tw_list[nb + 2] = base + 1
            else:
                # (v, u, apex): apex -> v at base+2; next (w, v, apex): v -> apex at nb+1
                tw_list[base + 2] = nb + 1
                tw_list[nb + 1] = base + 2
    if o > 0:
        # CCW hull: order[0] -> ... -> order[k-1] -> apex -> order[0]
        for i in range(k - 1):
            u = order[i]
            hnext[u] = order[i + 1]
            hedge[u] = 3 * i
        last = order[k - 1]
        hnext[last] = apex
        hedge[last] = 3 * (k - 2) + 1
        hnext[apex] = order[0]
        hedge[apex] = 2
    else:
        # CCW hull: order[k-1] -> ... -> order[0] -> apex -> order[k-1]
        for i in range(k - 1):
            v = order[i + 1]
            hnext[v] = order[i]
            hedge[v] = 3 * i
        first = order[0]
        hnext[first] = apex
        hedge[first] = 1
        hnext[apex] = order[k - 1]
        hedge[apex] = 3 * (k - 2) + 2
    for i in range(k + 1):
        v = order[i]
        hprev[hnext[v]] = v
    q = apex
    for idx in range(k + 1, n):
        p = order[idx]
        xp, yp = xs[p], ys[p]
        # Forward from q while the hull edge v -> hnext[v] sees p strictly.
        f = q
        while True:
            w = hnext[f]
            if _orient(xs[f], ys[f], xs[w], ys[w], xp, yp) >= 0:
                break
            f = w
        bk = q
        while True:
            w = hprev[bk]
            if _orient(xs[w], ys[w], xs[bk], ys[bk], xp, yp) >= 0:
                break
            bk = w
        # Visible chain bk -> ... -> f; one triangle (v, u, p) per edge u -> v.
        u = bk
        prev_spoke = -1  # half-edge p -> u of the previous triangle
        first_in = -1
        while u != f:
            v = hnext[u]
            e = hedge[u]
            base = 3 * m
            t_list[base] = v
            t_list[base + 1] = u
            t_list[base + 2] = p
            tw_list[base] = e
            tw_list[e] = base
            if prev_spoke >= 0:
                # this triangle's u -> p (base + 1) twins the previous p -> u
                tw_list[base + 1] = prev_spoke
                tw_list[prev_spoke] = base + 1
            else:
                first_in = base + 1
            prev_spoke = base + 2  # p -> v
            m += 1
            if u != bk:
                hnext[u] = -1
                hprev[u] = -1
            u = v
        hnext[bk] = p
        hprev[p] = bk
        hedge[bk] = first_in
        hnext[p] = f
        hprev[f] = p
        hedge[p] = prev_spoke
        q = p
    for arr, written in ((T, t_list), (H, tw_list)):
        if written:
            arr[np.fromiter(written.keys(), np.int64, len(written))] = np.fromiter(
                written.values(), np.int64, len(written)
            )
    return m


# ---------------------------------------------------------------------------
# Statistics of a repair that inserted points or filled the hull (repair._stats_in_place)


def stats_in_place(T, H, keep, tris_in, n):
    """``source_triangles`` and ``edges_changed`` in one pass (input triangles kept their slots).

    A slot that still holds its input triangle's vertex set is its own source;
    the other output triangles are looked up among the changed input triangles
    (by sorted vertex triple). An edge of a changed triangle is an input edge
    when its other triangle is unchanged or when a changed input triangle had
    it.
    """
    n = int(n)
    tris_in = np.asarray(tris_in, dtype=np.int64).reshape(-1, 3)
    keep = np.asarray(keep, dtype=bool)
    m_in, m = len(tris_in), len(keep)
    T3 = np.asarray(T[: 3 * m], dtype=np.int64).reshape(m, 3)
    same = np.zeros(m, bool)
    same[:m_in] = _same_vertex_sets(T3, tris_in)
    table = _first_row_by_set(tris_in, ~same[:m_in])
    changed_in = tris_in[~same[:m_in]]
    a, b = changed_in, changed_in[:, [1, 2, 0]]
    input_edges = set((np.minimum(a, b) * n + np.maximum(a, b)).reshape(-1).tolist())
    slots = np.flatnonzero(keep)
    src = np.full(len(slots), -1, np.int64)
    mine = same[slots]
    src[mine] = slots[mine]
    others = slots[~mine]
    src[~mine] = [table.get(r, -1) for r in _sorted_rows(T3[others])]
    tl = np.asarray(T[: 3 * m], dtype=np.int64).tolist()
    hl = np.asarray(H[: 3 * m], dtype=np.int64).tolist()
    kl = keep.tolist()
    sl = same.tolist()
    changed_edges = 0
    for s in others.tolist():
        for x in range(3 * s, 3 * s + 3):
            y = hl[x]
            if y >= 0:
                ty = y // 3
                if ty < m_in and sl[ty]:
                    continue  # shared with an unchanged input triangle
                if kl[ty] and y < x:
                    continue  # counted from its twin
            u = tl[x]
            v = tl[_nx(x)]
            if min(u, v) * n + max(u, v) not in input_edges:
                changed_edges += 1
    return src, changed_edges
