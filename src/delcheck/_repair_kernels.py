"""Compiled kernels of :mod:`delcheck.repair` for large meshes.

* :func:`lawson`: the flip loop, which also records what the statistics
  need (which edges are still input edges), and :func:`flip_stats`.
* :func:`rebuild`: the Delaunay triangulation of a point set by incremental
  insertion in a biased randomized Hilbert order (Bowyer-Watson with a ghost
  vertex for the outside of the hull), and :func:`rebuild_stats`, which
  puts it into the input's triangle slots.

Every predicate goes through the exact kernels of :mod:`delcheck._kernels`;
when one returns ``UNDECIDED`` (coordinates spanning extreme exponent
ranges) the kernel gives up with a status code and the caller takes the
slower path that settles such calls in Python.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from ._kernels import (
    _FILTER_FAIL,
    UNDECIDED,
    WORKSPACE_SIZE,
    _incircle_filter,
    _orient2d_filter,
    _prefetch,
    incircle_nb_ws,
    orient2d_nb_ws,
)

# ---------------------------------------------------------------------------
# Predicates: the float filter inlined, the exact stage called only when it fails


@njit(cache=True, nogil=True, inline="always")
def _orient(ax, ay, bx, by, cx, cy, work):
    r = _orient2d_filter(ax, ay, bx, by, cx, cy)
    if r != _FILTER_FAIL:
        return r
    return orient2d_nb_ws(ax, ay, bx, by, cx, cy, work)


@njit(cache=True, nogil=True, inline="always")
def _incircle(ax, ay, bx, by, cx, cy, dx, dy, work):
    r = _incircle_filter(ax, ay, bx, by, cx, cy, dx, dy)
    if r != _FILTER_FAIL:
        return r
    return incircle_nb_ws(ax, ay, bx, by, cx, cy, dx, dy, work)


# ---------------------------------------------------------------------------
# Insertion order: Hilbert curve, in rounds (BRIO)

_HILBERT_BITS = 16
_FIRST_ROUND = 1024  # points of the coarsest round (about)


# The Hilbert curve by a state table: for state s and quadrant q = 2 * xbit + ybit,
# _H_DIGIT[4 * s + q] is the curve's digit and _H_NEXT[4 * s + q] the next state.
_H_DIGIT = np.array([0, 1, 3, 2, 0, 3, 1, 2, 2, 3, 1, 0, 2, 1, 3, 0], dtype=np.int64)
_H_NEXT = np.array([1, 0, 3, 0, 0, 2, 1, 1, 2, 1, 2, 3, 3, 3, 0, 2], dtype=np.int64)


@njit(cache=True, nogil=True)
def _hilbert_keys(px, py, ids, bits):
    """Hilbert curve index of each point ``ids[i]`` on a ``2**bits`` grid over their bounding box."""
    k = ids.shape[0]
    xmin = np.inf
    xmax = -np.inf
    ymin = np.inf
    ymax = -np.inf
    for i in range(k):
        v = ids[i]
        xmin = min(xmin, px[v])
        xmax = max(xmax, px[v])
        ymin = min(ymin, py[v])
        ymax = max(ymax, py[v])
    side = (1 << bits) - 1
    # Halve before subtracting: the extent of finite coordinates may overflow.
    wx = xmax * 0.5 - xmin * 0.5
    wy = ymax * 0.5 - ymin * 0.5
    wx = wx if wx > 0 else 1.0
    wy = wy if wy > 0 else 1.0
    digit = _H_DIGIT
    nxt = _H_NEXT
    out = np.empty(k, np.int64)
    for i in range(k):
        v = ids[i]
        x = min(max(int((px[v] * 0.5 - xmin * 0.5) / wx * side), 0), side)
        y = min(max(int((py[v] * 0.5 - ymin * 0.5) / wy * side), 0), side)
        d = 0
        state = 0
        for level in range(bits - 1, -1, -1):
            q = 4 * state + 2 * ((x >> level) & 1) + ((y >> level) & 1)
            d = (d << 2) | digit[q]
            state = nxt[q]
        out[i] = d
    return out


@njit(cache=True, nogil=True)
def _radix_argsort(keys, nbits):
    """Stable argsort of non-negative keys below ``2**nbits`` (LSD radix, 13-bit digits).

    Keys travel with their indices, so every pass reads sequentially.
    """
    k = keys.shape[0]
    idx = np.arange(k)
    key = keys.copy()
    idx2 = np.empty(k, np.int64)
    key2 = np.empty(k, np.int64)
    shift = 0
    width = 13
    nb = 1 << width
    while shift < nbits:
        count = np.zeros(nb + 1, np.int64)
        for i in range(k):
            count[((key[i] >> shift) & (nb - 1)) + 1] += 1
        for b in range(nb):
            count[b + 1] += count[b]
        for i in range(k):
            x = key[i]
            b = (x >> shift) & (nb - 1)
            c = count[b]
            key2[c] = x
            idx2[c] = idx[i]
            count[b] = c + 1
        idx, idx2 = idx2, idx
        key, key2 = key2, key
        shift += width
    return idx


@njit(cache=True, nogil=True)
def insertion_order(px, py, ids):
    """``ids`` in a biased randomized insertion order (Amenta, Choi, Rote).

    Each point goes to a round by a fixed hash of its position in ``ids``
    (round ``r`` from the end holds about ``2**-(r+1)`` of the points); rounds
    are inserted coarsest first, each along a Hilbert curve. Deterministic.
    """
    k = ids.shape[0]
    keys = _hilbert_keys(px, py, ids, _HILBERT_BITS)
    rounds = 0
    while (_FIRST_ROUND << rounds) < k:
        rounds += 1
    for i in range(k):
        h = np.uint64(i + 1) * np.uint64(0x9E3779B97F4A7C15)
        h ^= h >> np.uint64(29)
        h *= np.uint64(0xBF58476D1CE4E5B9)
        h ^= h >> np.uint64(32)
        # trailing one bits: 0 with probability 1/2, 1 with 1/4, ...
        r = 0
        while r < rounds and (h >> np.uint64(r)) & np.uint64(1) == np.uint64(1):
            r += 1
        keys[i] |= np.int64(rounds - r) << (2 * _HILBERT_BITS)
    nbits = 2 * _HILBERT_BITS
    while (1 << (nbits - 2 * _HILBERT_BITS)) <= rounds:
        nbits += 1
    return ids[_radix_argsort(keys, nbits)]


# ---------------------------------------------------------------------------
# Incremental Delaunay triangulation


@njit(cache=True, nogil=True, inline="always")
def _nx(e):
    return e - 2 if e % 3 == 2 else e + 1


@njit(cache=True, nogil=True, inline="always")
def _pv(e):
    return e + 2 if e % 3 == 0 else e - 1


@njit(cache=True, nogil=True, inline="always")
def _ghost_conflict(q, x, y, p, work):
    """Is ``p`` in conflict with the ghost triangle whose finite edge is ``x -> y``?

    The hull edge is ``y -> x``; ``p`` conflicts when it lies strictly outside
    it, or on it strictly between its endpoints. Returns 1, 0 or UNDECIDED.
    """
    o = _orient(q[x, 0], q[x, 1], q[y, 0], q[y, 1], q[p, 0], q[p, 1], work)
    if o == UNDECIDED:
        return UNDECIDED
    if o > 0:
        return 1
    if o < 0:
        return 0
    if q[x, 0] != q[y, 0]:
        lo = min(q[x, 0], q[y, 0])
        hi = max(q[x, 0], q[y, 0])
        return 1 if lo < q[p, 0] < hi else 0
    lo = min(q[x, 1], q[y, 1])
    hi = max(q[x, 1], q[y, 1])
    return 1 if lo < q[p, 1] < hi else 0


BUILD_OK, BUILD_UNDECIDED, BUILD_COLLINEAR, BUILD_STUCK, BUILD_DUPLICATE, BUILD_CANCELLED = 0, 1, 2, 3, 4, 5


@njit(cache=True, nogil=True)
def delaunay_build(q, cancel, index):
    """Delaunay triangulation of the points ``q`` (shape (k, 2)), inserted in their order.

    Bowyer-Watson insertion: locate the point by a visibility walk from the
    last inserted point, collect the triangles whose circumcircle contains it
    strictly (its conflict region, a star-shaped polygon), and join its
    boundary to the point. The outside of the convex hull is covered by ghost
    triangles on vertex ``k``; a point conflicts with one when it lies strictly
    outside its hull edge or in the relative interior of that edge.

    ``index``: an empty integer array whose dtype the triangle arrays take
    (int32 when ``6 * k`` fits, for speed). Returns ``(T, H, m, status,
    degenerate)``: ``T`` / ``H`` hold ``m``
    triangles (ghosts included, ``k`` as their vertex) and their twin
    half-edges; ``status`` is ``BUILD_OK``, or ``BUILD_UNDECIDED`` (an exact
    kernel was undecided), ``BUILD_COLLINEAR`` (all points collinear, or the
    first two coincide), ``BUILD_STUCK`` (a walk did not terminate; never
    expected), ``BUILD_DUPLICATE`` (two points coincide) or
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
    k = q.shape[0]
    g = k  # the ghost vertex
    cap = 2 * k + 8
    T = np.empty(3 * cap, index.dtype)
    H = np.empty(3 * cap, index.dtype)
    mark = np.zeros(cap, index.dtype)
    start_tri = np.empty(k + 1, index.dtype)
    # Scratch for one insertion; never larger than the whole triangulation.
    cavity = np.empty(cap, index.dtype)
    stack = np.empty(cap, index.dtype)
    bu = np.empty(cap + 2, index.dtype)
    bv = np.empty(cap + 2, index.dtype)
    btw = np.empty(cap + 2, index.dtype)
    work = np.empty(WORKSPACE_SIZE)
    degenerate = False
    if k < 3:
        return T, H, 0, 2, False
    # The first point not collinear with points 0 and 1.
    third = -1
    o = 0
    for r in range(2, k):
        o = _orient(q[0, 0], q[0, 1], q[1, 0], q[1, 1], q[r, 0], q[r, 1], work)
        if o == UNDECIDED:
            return T, H, 0, 1, False
        if o != 0:
            third = r
            break
    if third < 0:
        return T, H, 0, 2, False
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
        return T, H, m, 5, degenerate
    for r in range(2, k):
        if r == third:
            continue
        if (r & 4095) == 0 and cancel[0] != 0:
            return T, H, m, 5, degenerate
        p = r
        pxr = q[p, 0]
        pyr = q[p, 1]
        # -- locate: a visibility walk through real triangles
        t = start
        came = -1
        steps = 0
        located = -1
        while located < 0:
            steps += 1
            if steps > 4 * m + 100:
                return T, H, m, 3, degenerate
            base = 3 * t
            moved = False
            for j in range(3):
                e = base + (j + steps) % 3
                if e == came:
                    continue
                u = T[e]
                v = T[_nx(e)]
                o = _orient(q[u, 0], q[u, 1], q[v, 0], q[v, 1], pxr, pyr, work)
                if o == UNDECIDED:
                    return T, H, m, 1, degenerate
                if o < 0:
                    tw = H[e]
                    t = tw // 3
                    came = tw
                    moved = True
                    break
            if not moved:
                located = t
                for j in range(3):
                    u = T[3 * t + j]
                    if q[u, 0] == pxr and q[u, 1] == pyr:
                        return T, H, m, 4, degenerate
            elif T[3 * t] == g or T[3 * t + 1] == g or T[3 * t + 2] == g:
                located = t  # stepped over the hull: p is outside, in conflict with this ghost
        # -- the conflict region, by a search from the located triangle
        stamp += 1
        mark[located] = stamp
        stack[0] = located
        sp = 1
        nc = 0
        nb = 0
        while sp > 0:
            sp -= 1
            t = stack[sp]
            cavity[nc] = t
            nc += 1
            for j in range(3):
                e = 3 * t + j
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
                        inside = _ghost_conflict(q, x0, x1, p, work)
                    elif x0 == g:
                        inside = _ghost_conflict(q, x1, x2, p, work)
                    elif x1 == g:
                        inside = _ghost_conflict(q, x2, x0, p, work)
                    else:
                        inside = _incircle(q[x0, 0], q[x0, 1], q[x1, 0], q[x1, 1], q[x2, 0], q[x2, 1], pxr, pyr, work)
                        if inside == 0:
                            degenerate = True
                    if inside == UNDECIDED:
                        return T, H, m, 1, degenerate
                if inside > 0:
                    mark[w] = stamp
                    stack[sp] = w
                    sp += 1
                else:
                    mark[w] = -stamp
                    bu[nb] = T[e]
                    bv[nb] = T[_nx(e)]
                    btw[nb] = tw
                    nb += 1
        # -- join the boundary of the region to p: nb = nc + 2 new triangles
        if m + 2 > cap:
            return T, H, m, 3, degenerate
        for i in range(nb):
            s = cavity[i] if i < nc else m + (i - nc)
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
        for i in range(nb):
            s = cavity[i] if i < nc else m - 2 + (i - nc)
            base = 3 * s
            f = start_tri[bv[i]]
            H[base + 1] = f + 2
            H[f + 2] = base + 1
            if bu[i] != g and bv[i] != g:
                start = s
    return T, H, m, 0, degenerate


@njit(cache=True, nogil=True)
def rebuild(px, py, ids, cancel, index):
    """The Delaunay triangulation of the distinct points ``ids`` (see :func:`delaunay_build`).

    Returns ``(T, H, m, order, q, status, degenerate)``: the raw result of
    :func:`delaunay_build` on the points in :func:`insertion_order` (``order``
    maps its vertex ids, the insertion ranks, to the original ones; ``q`` holds
    their coordinates; ``index`` the dtype of ``T`` / ``H``); see
    :func:`finish` and :func:`reconcile`.
    """
    order = insertion_order(px, py, ids)
    k = order.shape[0]
    q = np.empty((k, 2))
    for i in range(k):
        q[i, 0] = px[order[i]]
        q[i, 1] = py[order[i]]
    T, H, m, status, degenerate = delaunay_build(q, cancel, index)
    return T, H, m, order, q, status, degenerate


@njit(cache=True, nogil=True)
def finish(T, H, m, order, n):
    """The triangles of a :func:`rebuild` result in the original ids, and their edges.

    Returns ``(triangles, edge_keys)``: counter-clockwise triangles, shape
    (m', 3), ghosts dropped; the key ``min * n + max`` of each edge, once.
    """
    k = order.shape[0]
    tri = np.empty((m, 3), np.int64)
    keys = np.empty(3 * m, np.int64)
    r = 0
    nk = 0
    for t in range(m):
        a = T[3 * t]
        b = T[3 * t + 1]
        c = T[3 * t + 2]
        if a == k or b == k or c == k:
            # A ghost (x, y, k): its hull edge's real half-edge y -> x gave the
            # key when order[y] < order[x]; give it here otherwise.
            if a == k:
                x, y = b, c
            elif b == k:
                x, y = c, a
            else:
                x, y = a, b
            ox = order[x]
            oy = order[y]
            if ox < oy:
                keys[nk] = ox * n + oy
                nk += 1
            continue
        oa = order[a]
        ob = order[b]
        oc = order[c]
        tri[r, 0] = oa
        tri[r, 1] = ob
        tri[r, 2] = oc
        r += 1
        if oa < ob:
            keys[nk] = oa * n + ob
            nk += 1
        if ob < oc:
            keys[nk] = ob * n + oc
            nk += 1
        if oc < oa:
            keys[nk] = oc * n + oa
            nk += 1
    return tri[:r], keys[:nk]


@njit(cache=True, nogil=True)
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
    flips)``: status ``BUILD_OK``, or ``BUILD_UNDECIDED`` when an exact kernel
    was, or ``BUILD_STUCK`` when the searches around vertices took more than
    ``64 * m`` steps in all (vertices of huge degree); the caller then uses
    its slower path.
    """
    k = q.shape[0]
    g = k
    work = np.empty(WORKSPACE_SIZE)
    vh = np.full(k + 1, -1, np.int64)  # a half-edge leaving each vertex
    degree = np.zeros(k + 1, np.int64)
    for e in range(3 * m):
        vh[T[e]] = e
        degree[T[e]] += 1
    budget = 64 * m
    flips = 0
    for i in range(us.shape[0]):
        u = us[i]
        v = vs[i]
        if degree[v] < degree[u]:
            u, v = v, u
        while True:
            # the triangle (u, a, b) around u whose wedge holds the direction to v
            e0 = vh[u]
            e = e0
            found = -1
            present = False
            for _ in range(3 * m):
                a = T[_nx(e)]
                b = T[_pv(e)]
                if a == v or b == v:
                    present = True
                    break
                if a != g and b != g:
                    o1 = _orient(q[u, 0], q[u, 1], q[a, 0], q[a, 1], q[v, 0], q[v, 1], work)
                    o2 = _orient(q[u, 0], q[u, 1], q[b, 0], q[b, 1], q[v, 0], q[v, 1], work)
                    if o1 == UNDECIDED or o2 == UNDECIDED:
                        return 1, flips
                    if o1 > 0 and o2 < 0:
                        found = e
                        break
                e = H[_pv(e)]  # u -> b: the next triangle counterclockwise
                budget -= 1
                if e == e0 or budget < 0:
                    break
            if budget < 0:
                return 3, flips
            if present or found < 0:
                break
            x = _nx(found)  # a -> b, crossed by u -> v
            tw = H[x]
            c = T[_pv(tw)]
            if c == g:
                break
            a = T[x]
            b = T[_nx(x)]
            s = _incircle(q[u, 0], q[u, 1], q[a, 0], q[a, 1], q[b, 0], q[b, 1], q[c, 0], q[c, 1], work)
            if s == UNDECIDED:
                return 1, flips
            if s != 0:
                break  # a strictly Delaunay edge in the way: u - v is not a Delaunay edge
            # flip a - b into u - c: triangles (c, b, u) in x's slot, (u, a, c) in tw's
            al = _nx(x)
            ar = _pv(x)
            br = _nx(tw)
            bl = _pv(tw)
            T[x] = c
            T[tw] = u
            hbl = H[bl]
            har = H[ar]
            H[x] = hbl
            H[hbl] = x
            H[tw] = har
            H[har] = tw
            H[ar] = bl
            H[bl] = ar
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
    return 0, flips


@njit(cache=True, nogil=True)
def sorted_difference(a, b):
    """The values of the sorted, duplicate-free ``a`` that are not in the sorted ``b``."""
    out = np.empty(a.shape[0], a.dtype)
    i = 0
    j = 0
    r = 0
    while i < a.shape[0]:
        if j < b.shape[0] and b[j] < a[i]:
            j += 1
        elif j < b.shape[0] and b[j] == a[i]:
            i += 1
            j += 1
        else:
            out[r] = a[i]
            r += 1
            i += 1
    return out[:r]


# ---------------------------------------------------------------------------
# The Lawson flip loop, with the bookkeeping for the statistics

# ctl slots of :func:`lawson`
SP, FLIPS, NREMOVED, SEED, M3, LIMIT, SP0, STATUS, LOWWATER, PROBE, TRACK = range(11)
CTL_SIZE = 11
SEED_NONE, SEED_ALL, SEED_SIGNS = 0, 1, 2
DONE, OVER_LIMIT = 0, 1


@njit(cache=True, nogil=True, inline="always")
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


@njit(cache=True, nogil=True)
def _flip(T, H, fixed, made, stack, sp, instack, e, removed, nrem, n, track):
    """Flip the interior edge ``e`` and push the four outer edges of its quad.

    Triangle ``(a, b, c)`` holds ``e = a -> b`` and its twin's triangle
    ``(b, a, d)``; afterwards they are ``(d, b, c)`` and ``(c, a, d)`` in the
    same slots, with the new diagonal ``c - d``. ``made`` (1: the edge in this
    slot was made by a flip, 0: it is an input edge) moves with the edges; the
    new diagonal gets 1. With ``track``, a removed input edge is appended to
    ``removed`` (key ``min * n + max``). Returns ``(sp, nrem)``.
    """
    tw = H[e]
    al = _nx(e)
    ar = _pv(e)
    br = _nx(tw)
    bl = _pv(tw)
    if track and made[e] == 0:
        a = T[e]
        b = T[al]
        removed[nrem] = min(a, b) * n + max(a, b)
        nrem += 1
    p0 = T[ar]
    p1 = T[bl]
    T[e] = p1
    T[tw] = p0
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
    sp = _push(stack, sp, instack, H, fixed, e)
    sp = _push(stack, sp, instack, H, fixed, al)
    sp = _push(stack, sp, instack, H, fixed, tw)
    sp = _push(stack, sp, instack, H, fixed, br)
    return sp, nrem


@njit(cache=True, nogil=True)
def lawson(T, H, fixed, made, xy, stack, instack, ctl, signs, removed, res_e, res_quad, res_sign, pend_e, pend_quad):
    """The Lawson flip loop over the flat arrays; returns the number of pending edges.

    ``xy``: the points, shape (n, 2), C-contiguous.

    ``ctl`` (int64, :data:`CTL_SIZE`) carries the state between calls: the
    stack size ``SP``, ``FLIPS`` and ``NREMOVED`` so far (see :func:`_flip`
    for ``made`` and ``removed``, recorded when ``TRACK`` is set). ``SEED`` first
    fills the stack (then is reset): ``SEED_ALL`` every interior non-fixed
    edge by its smaller half-edge id, ascending, ``SEED_SIGNS`` only those
    whose ``signs`` (the check's in-circle signs, by smaller half-edge) are
    1 or ``UNDECIDED``, the others being locally Delaunay already; ``M3`` is
    the number of half-edges.

    Half-edges are popped and flipped when their quad fails the exact
    in-circle test strictly, so cocircular edges are never flipped. An edge
    the kernel cannot decide goes to ``pend_e`` / ``pend_quad`` (vertices
    ``a, b, c, d``) and is skipped; the call returns when the stack is empty
    or ``pend_e`` is full. The caller decides those exactly and passes them
    back as ``res_e`` / ``res_quad`` / ``res_sign``: one whose quad is
    unchanged is flipped when its sign is > 0, one whose quad changed is
    queued again.

    With ``LIMIT`` >= 0 the loop stops early with ``STATUS = OVER_LIMIT``
    when it has done more flips than that, or when, once ``PROBE`` (1% or
    1000) of the ``SP0`` edges queued by the seeding are settled, the flips
    so far extrapolate to more (the caller may then rebuild instead, or
    clear ``LIMIT`` and call again to go on).
    """
    work = np.empty(WORKSPACE_SIZE)
    n = xy.shape[0]
    sp = ctl[SP]
    flips = ctl[FLIPS]
    nrem = ctl[NREMOVED]
    track = ctl[TRACK] != 0
    if ctl[SEED] != SEED_NONE:
        mode = ctl[SEED]
        ctl[SEED] = SEED_NONE
        sp = 0
        for e in range(ctl[M3]):
            t = H[e]
            if (
                t > e
                and fixed[e] == 0
                and fixed[t] == 0
                and (mode == SEED_ALL or signs[e] == 1 or signs[e] == UNDECIDED)
            ):
                stack[sp] = e
                instack[e] = 1
                sp += 1
            elif instack[e] != 0:  # (reading leaves a fresh zeroed array untouched)
                instack[e] = 0
        ctl[SP0] = sp
        ctl[LOWWATER] = sp
        ctl[PROBE] = max(1000, sp // 100)
    for k in range(res_e.shape[0]):
        e = res_e[k]
        tw = H[e]
        if tw < 0 or fixed[e] != 0:
            continue
        if (
            T[e] != res_quad[k, 0]
            or T[_nx(e)] != res_quad[k, 1]
            or T[_pv(e)] != res_quad[k, 2]
            or T[_pv(tw)] != res_quad[k, 3]
        ):
            sp = _push(stack, sp, instack, H, fixed, e)
            continue
        if res_sign[k] > 0:
            sp, nrem = _flip(T, H, fixed, made, stack, sp, instack, e, removed, nrem, n, track)
            flips += 1
    limit = ctl[LIMIT]
    sp0 = ctl[SP0]
    lowwater = ctl[LOWWATER]
    probe = ctl[PROBE]
    cap = pend_e.shape[0]
    npend = 0
    status = DONE
    while sp > 0 and npend < cap:
        # The loop is bound by memory latency (vertex ids are in no spatial
        # order): fetch, in stages, what the edges a few places down the
        # stack will need.
        if sp > 16:
            f = stack[sp - 17]
            _prefetch(T, f)
            _prefetch(H, f)
        if sp > 8:
            f = stack[sp - 9]
            _prefetch(xy, T[f])
            _prefetch(xy, T[_nx(f)])
            _prefetch(xy, T[_pv(f)])
            g = H[f]
            if g >= 0:
                _prefetch(T, _pv(g))
        if sp > 4:
            g = H[stack[sp - 5]]
            if g >= 0:
                _prefetch(xy, T[_pv(g)])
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
        e = stack[sp]
        instack[e] = 0
        tw = H[e]
        if tw < 0 or fixed[e] != 0:
            continue
        a = T[e]
        b = T[_nx(e)]
        c = T[_pv(e)]
        d = T[_pv(tw)]
        s = _incircle(xy[c, 0], xy[c, 1], xy[a, 0], xy[a, 1], xy[b, 0], xy[b, 1], xy[d, 0], xy[d, 1], work)
        if s == UNDECIDED:
            pend_e[npend] = e
            pend_quad[npend, 0] = a
            pend_quad[npend, 1] = b
            pend_quad[npend, 2] = c
            pend_quad[npend, 3] = d
            npend += 1
        elif s > 0:
            sp, nrem = _flip(T, H, fixed, made, stack, sp, instack, e, removed, nrem, n, track)
            flips += 1
    ctl[SP] = sp
    ctl[FLIPS] = flips
    ctl[NREMOVED] = nrem
    ctl[STATUS] = status
    ctl[LOWWATER] = lowwater
    ctl[PROBE] = probe
    return npend


@njit(cache=True, nogil=True, inline="always")
def _inside(h, e0, e1):
    """Half-edge ``h`` is on the boundary (-1) or among half-edges ``e0..e1-1``."""
    return h < 0 or (e0 <= h < e1)


@njit(cache=True, nogil=True)
def lawson_region(T, H, fixed, made, xy, stack, instack, signs, removed, deferred, lo, hi, track, limit, out):
    """The Lawson loop confined to triangles ``lo..hi-1``: a part of :func:`lawson`'s first pass.

    Parts with disjoint ranges may run at the same time, each in a thread:
    a part reads and writes only the entries of its own half-edges
    ``e0 = 3 lo .. e1 = 3 hi`` (a twin's id is read, never what it points
    to outside). So it flips an edge only when both its triangles and the
    triangles across its quad's four outer edges are its own, and hands
    every other edge it meets to the caller in ``deferred[e0:]`` (with
    ``instack`` 2: not queued again here); so does an undecided in-circle
    test. Its result is then the same whatever else runs, and the same with
    the parts one after the other.

    Seeds like ``SEED_SIGNS``: the edges whose ``signs`` are 1 or
    ``UNDECIDED``, by smaller half-edge. Its stack is ``stack[e0:e1]`` (each
    edge at most once there). Input edges it removes (with ``track``, see
    :func:`_flip`) go to ``removed``, of this part alone. With ``limit`` >=
    0, it stops as :func:`lawson` does (``PROBE`` on its own seeds), and
    defers what its stack still holds.

    ``out`` (int64, 4) receives the flips, the end of ``deferred``, the
    number of ``removed`` entries and the status (``DONE`` or ``OVER_LIMIT``).
    """
    work = np.empty(WORKSPACE_SIZE)
    n = xy.shape[0]
    e0, e1 = 3 * lo, 3 * hi
    sp = e0
    nd = e0
    for e in range(e0, e1):
        if instack[e] != 0:  # (reading leaves a fresh zeroed array untouched)
            instack[e] = 0
        t = H[e]
        if t > e and fixed[e] == 0 and (signs[e] == 1 or signs[e] == UNDECIDED):
            if t >= e1:  # (its fixed flag is another part's)
                instack[e] = 2
                deferred[nd] = e
                nd += 1
            elif fixed[t] == 0:
                instack[e] = 1
                stack[sp] = e
                sp += 1
    sp0 = sp - e0
    lowwater = sp
    probe = max(1000, sp0 // 100)
    flips = 0
    nrem = 0
    status = DONE
    while sp > e0:
        if sp - e0 > 16:  # prefetch, as in lawson
            f = stack[sp - 17]
            _prefetch(T, f)
            _prefetch(H, f)
        if sp - e0 > 8:
            f = stack[sp - 9]
            _prefetch(xy, T[f])
            _prefetch(xy, T[_nx(f)])
            _prefetch(xy, T[_pv(f)])
            g = H[f]
            if e0 <= g < e1:
                _prefetch(T, _pv(g))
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
        e = stack[sp]
        instack[e] = 0
        tw = H[e]
        if tw < 0 or fixed[e] != 0:
            continue
        if not (e0 <= tw < e1):
            instack[e] = 2
            deferred[nd] = e
            nd += 1
            continue
        a = T[e]
        b = T[_nx(e)]
        c = T[_pv(e)]
        d = T[_pv(tw)]
        s = _incircle(xy[c, 0], xy[c, 1], xy[a, 0], xy[a, 1], xy[b, 0], xy[b, 1], xy[d, 0], xy[d, 1], work)
        if s != UNDECIDED and s <= 0:
            continue
        if (
            s == UNDECIDED
            or not _inside(H[_nx(e)], e0, e1)
            or not _inside(H[_pv(e)], e0, e1)
            or not _inside(H[_nx(tw)], e0, e1)
            or not _inside(H[_pv(tw)], e0, e1)
        ):
            instack[e] = 2
            deferred[nd] = e
            nd += 1
            continue
        sp, nrem = _flip(T, H, fixed, made, stack, sp, instack, e, removed, nrem, n, track)
        flips += 1
    while sp > e0:  # stopped early: the rest goes to the caller
        sp -= 1
        e = stack[sp]
        instack[e] = 2
        deferred[nd] = e
        nd += 1
    out[0] = flips
    out[1] = nd
    out[2] = nrem
    out[3] = status


@njit(cache=True, nogil=True)
def seed_deferred(stack, instack, ctl, deferred, bounds):
    """Queue the edges the parts of :func:`lawson_region` deferred, part by part, for :func:`lawson`.

    ``bounds`` (int64, (parts, 2)): each part's ``deferred[start:end]``.
    Sets ``SP`` as seeding does, with no probe (only ``LIMIT`` applies from
    here); every ``instack`` 2 becomes 1.
    """
    sp = 0
    for k in range(bounds.shape[0]):
        for i in range(bounds[k, 0], bounds[k, 1]):
            e = deferred[i]
            instack[e] = 1
            stack[sp] = e
            sp += 1
    ctl[SP] = sp
    ctl[SEED] = SEED_NONE
    ctl[SP0] = sp
    ctl[LOWWATER] = sp
    ctl[PROBE] = 0  # the parts probed their own seeds; the flips so far are theirs


# ---------------------------------------------------------------------------
# Statistics


@njit(cache=True, nogil=True, inline="always")
def _hash_slot(key, mask):
    h = np.uint64(key) * np.uint64(0x9E3779B97F4A7C15)
    return np.int64((h >> np.uint64(20)) & np.uint64(mask))


@njit(cache=True, nogil=True, inline="always")
def _triple_key(a, b, c):
    lo = min(a, min(b, c))
    hi = max(a, max(b, c))
    mid = a + b + c - lo - hi
    return (lo * np.int64(0x100000001B3) + mid) * np.int64(0x1000193) + hi, lo, mid, hi


@njit(cache=True, nogil=True)
def _table_size(count):
    size = 16
    while size < 2 * count + 16:
        size *= 2
    return size


_BITMAP_BITS = 24  # a 2 MB prefilter (fits in cache) in front of the hash tables
_BITMAP_MASK = (1 << _BITMAP_BITS) - 1


@njit(cache=True, nogil=True, inline="always")
def _bit_set(bitmap, key):
    b = _hash_slot(key, _BITMAP_MASK)
    bitmap[b >> 6] |= np.uint64(1) << np.uint64(b & 63)


@njit(cache=True, nogil=True, inline="always")
def _bit_test(bitmap, key):
    b = _hash_slot(key, _BITMAP_MASK)
    return bitmap[b >> 6] & (np.uint64(1) << np.uint64(b & 63)) != np.uint64(0)


@njit(cache=True, nogil=True)
def _triangle_table(tris, use):
    """Open-addressing table of the rows ``s`` of ``tris`` with ``use[s]``, keyed by vertex set.

    Returns ``(table, bitmap)``: ``table`` holds row ids (-1 when free);
    ``bitmap`` has the bit of every stored key set, so that most absent
    triangles are rejected without touching the table.
    """
    count = 0
    for s in range(tris.shape[0]):
        if use[s]:
            count += 1
    size = _table_size(count)
    table = np.full(size, -1, np.int64)
    bitmap = np.zeros(1 << (_BITMAP_BITS - 6), np.uint64)
    mask = size - 1
    for s in range(tris.shape[0]):
        if not use[s]:
            continue
        key, _, _, _ = _triple_key(tris[s, 0], tris[s, 1], tris[s, 2])
        _bit_set(bitmap, key)
        i = _hash_slot(key, mask)
        while table[i] >= 0:
            i = (i + 1) & mask
        table[i] = s
    return table, bitmap


@njit(cache=True, nogil=True)
def _triangle_lookup(table, bitmap, tris, a, b, c):
    """The smallest row of ``tris`` in ``table`` with vertex set ``{a, b, c}``, or -1."""
    key, lo, mid, hi = _triple_key(a, b, c)
    if not _bit_test(bitmap, key):
        return -1
    mask = table.shape[0] - 1
    i = _hash_slot(key, mask)
    best = -1
    while table[i] >= 0:
        s = table[i]
        _, xl, xm, xh = _triple_key(tris[s, 0], tris[s, 1], tris[s, 2])
        if xl == lo and xm == mid and xh == hi and (best < 0 or s < best):
            best = s
        i = (i + 1) & mask
    return best


@njit(cache=True, nogil=True)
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
    size = _table_size(nremoved)
    mask = size - 1
    table = np.full(size, -1, np.int64)
    bitmap = np.zeros(1 << (_BITMAP_BITS - 6), np.uint64)
    for i in range(nremoved):
        key = removed[i]
        _bit_set(bitmap, key)
        j = _hash_slot(key, mask)
        while table[j] >= 0 and table[j] != key:
            j = (j + 1) & mask
        table[j] = key
    changed_edges = 0
    for e in range(3 * m):
        tw = H[e]
        if 0 <= tw < e:
            continue
        v = 1 - made[e]
        if v == 0 and nremoved > 0:
            a = T[e]
            b = T[_nx(e)]
            key = min(a, b) * n + max(a, b)
            if _bit_test(bitmap, key):
                j = _hash_slot(key, mask)
                while table[j] >= 0:
                    if table[j] == key:
                        v = 1
                        break
                    j = (j + 1) & mask
        if v == 0:
            changed_edges += 1
        inp[e] = v
        if tw >= 0:
            inp[tw] = v
    m_in = tris_in.shape[0]
    same = np.zeros(m_in, np.bool_)
    candidates = 0
    for s in range(m):
        a, b, c = T[3 * s], T[3 * s + 1], T[3 * s + 2]
        if s < m_in:
            x, y, z = tris_in[s, 0], tris_in[s, 1], tris_in[s, 2]
            if (a == x or a == y or a == z) and (b == x or b == y or b == z) and (c == x or c == y or c == z):
                same[s] = True
                src[s] = s
                continue
        if inp[3 * s] != 0 and inp[3 * s + 1] != 0 and inp[3 * s + 2] != 0:
            src[s] = -2
            candidates += 1
        else:
            src[s] = -1
    if candidates:
        changed = ~same
        ttable, bitmap = _triangle_table(tris_in, changed)
        for s in range(m):
            if src[s] == -2:
                src[s] = _triangle_lookup(ttable, bitmap, tris_in, T[3 * s], T[3 * s + 1], T[3 * s + 2])
    return changed_edges


@njit(cache=True, nogil=True)
def edge_flags(h_in, signs):
    """Per input triangle, what :func:`rebuild_stats` needs of its twins (before flips change them).

    Bit ``j``: edge ``j`` fails (in-circle sign 1); bit ``3 + j``: half-edge
    ``j`` stands for its edge (it is the larger of the two, or the only one).
    """
    m = h_in.shape[0] // 3
    flags = np.zeros(m, np.uint8)
    for s in range(m):
        f = 0
        for j in range(3):
            e = 3 * s + j
            tw = h_in[e]
            if tw >= 0 and signs[min(e, tw)] == 1:
                f |= 1 << j
            if tw < e:
                f |= 8 << j
        flags[s] = f
    return flags


@njit(cache=True, nogil=True)
def rebuild_stats(tri, tris_in, flags, out, src):
    """Place a rebuilt triangulation in the input's slots.

    ``tri``: the Delaunay triangulation (as from :func:`rebuild`), with as
    many triangles as the input ``tris_in`` (CCW, the same points and hull);
    ``flags`` from :func:`edge_flags`. An input edge whose in-circle sign is
    1 is in no Delaunay triangulation, nor is an input triangle with such an
    edge; the other input triangles that pass a bitmap of the rebuilt ones
    are hashed, and each rebuilt triangle found among them goes to that slot
    with the input's vertex order. The other rebuilt triangles fill the free
    slots in order.

    Fills ``out`` (the triangles, (m, 3)) and ``src`` (``source_triangles``,
    (m,)).
    """
    m = tris_in.shape[0]
    rebuilt = np.zeros(1 << (_BITMAP_BITS - 6), np.uint64)
    for j in range(tri.shape[0]):
        key, _, _, _ = _triple_key(tri[j, 0], tri[j, 1], tri[j, 2])
        _bit_set(rebuilt, key)
    cand = np.empty(m, np.bool_)
    for s in range(m):
        ok = (flags[s] & 7) == 0
        if ok:
            key, _, _, _ = _triple_key(tris_in[s, 0], tris_in[s, 1], tris_in[s, 2])
            ok = _bit_test(rebuilt, key)
        cand[s] = ok
    table, bitmap = _triangle_table(tris_in, cand)
    src[:] = -1
    is_new = np.empty(tri.shape[0], np.bool_)
    for j in range(tri.shape[0]):
        s = _triangle_lookup(table, bitmap, tris_in, tri[j, 0], tri[j, 1], tri[j, 2])
        if s >= 0:
            out[s, 0] = tris_in[s, 0]
            out[s, 1] = tris_in[s, 1]
            out[s, 2] = tris_in[s, 2]
            src[s] = s
        is_new[j] = s < 0
    s = 0
    for j in range(tri.shape[0]):
        if not is_new[j]:
            continue
        while src[s] >= 0:
            s += 1
        out[s, 0] = tri[j, 0]
        out[s, 1] = tri[j, 1]
        out[s, 2] = tri[j, 2]
        s += 1


@njit(cache=True, nogil=True)
def input_edge_keys(tris_in, flags, n, ikeys):
    """Into ``ikeys`` (room for ``3 * m``), the keys ``min * n + max`` of the input edges that
    may be Delaunay (those that do not fail; see :func:`edge_flags`), each once; returns their number."""
    m = tris_in.shape[0]
    r = 0
    for s in range(m):
        f = flags[s]
        for j in range(3):
            if (f >> (3 + j)) & 1 and not (f >> j) & 1:
                a = tris_in[s, j]
                b = tris_in[s, (j + 1) % 3]
                ikeys[r] = min(a, b) * n + max(a, b)
                r += 1
    return r


@njit(cache=True, nogil=True)
def shared_candidates(a, b):
    """Drop from the duplicate-free arrays ``a`` and ``b`` values the other surely lacks.

    Two bitmap passes (``b`` against a bitmap of ``a``, then ``a`` against
    one of what is left of ``b``) compact the survivors to the front of each
    array; returns their numbers ``(na, nb)``. Every value the two share
    survives.
    """
    bits = np.zeros(1 << (_BITMAP_BITS - 6), np.uint64)
    for i in range(a.shape[0]):
        _bit_set(bits, a[i])
    nb = 0
    for i in range(b.shape[0]):
        x = b[i]
        if _bit_test(bits, x):
            b[nb] = x
            nb += 1
    # The second pass hashes differently: the survivors of ``b`` all share
    # bits of the first kind with ``a``.
    bits[:] = 0
    for i in range(nb):
        _bit_set(bits, b[i] ^ np.int64(0x5BD1E9955BD1E995))
    na = 0
    for i in range(a.shape[0]):
        x = a[i]
        if _bit_test(bits, x ^ np.int64(0x5BD1E9955BD1E995)):
            a[na] = x
            na += 1
    return na, nb


@njit(cache=True, nogil=True)
def count_common(a, b):
    """How many values two sorted, duplicate-free arrays share."""
    i = 0
    j = 0
    c = 0
    while i < a.shape[0] and j < b.shape[0]:
        if a[i] < b[j]:
            i += 1
        elif a[i] > b[j]:
            j += 1
        else:
            c += 1
            i += 1
            j += 1
    return c


# ---------------------------------------------------------------------------
# The self-check of a result that flips alone made (see repair._check_flips)

CHECK_OK = 0
CHECK_WRONG = 1  # something is certainly wrong with the result
CHECK_UNSURE = 2  # a predicate the kernel could not decide
_AHEAD = 32  # how many triangles or half-edges ahead to prefetch


@njit(cache=True, nogil=True)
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

    ``used`` (uint8, ``n``, zeroed) and ``changed`` (uint8, ``m``) are scratch.
    Returns ``(status, boundary half-edges, cocircular edges)``, ``status``
    one of :data:`CHECK_OK`, :data:`CHECK_WRONG` (a vertex id out of range,
    a triangle not strictly counter-clockwise, a twin that is not one, a
    failing edge, an unused point) or :data:`CHECK_UNSURE`.
    """
    work = np.empty(WORKSPACE_SIZE)
    n = xy.shape[0]
    m3 = T.shape[0]
    if H.shape[0] != m3 or T_ref.shape[0] != m3 or signs_ref.shape[0] != m3 or m3 % 3 != 0:
        return CHECK_WRONG, 0, 0
    status = CHECK_OK
    m = m3 // 3
    for t in range(m):
        if t + _AHEAD < m:  # bound by memory latency (vertex ids in no spatial order), as lawson
            u = 3 * (t + _AHEAD)
            if 0 <= T[u] < n and 0 <= T[u + 1] < n and 0 <= T[u + 2] < n:
                _prefetch(xy, T[u])
                _prefetch(xy, T[u + 1])
                _prefetch(xy, T[u + 2])
        a, b, c = T[3 * t], T[3 * t + 1], T[3 * t + 2]
        if a < 0 or a >= n or b < 0 or b >= n or c < 0 or c >= n:
            return CHECK_WRONG, 0, 0
        used[a] = 1
        used[b] = 1
        used[c] = 1
        if a == T_ref[3 * t] and b == T_ref[3 * t + 1] and c == T_ref[3 * t + 2]:
            changed[t] = 0
            continue
        changed[t] = 1
        r = _orient(xy[a, 0], xy[a, 1], xy[b, 0], xy[b, 1], xy[c, 0], xy[c, 1], work)
        if r == UNDECIDED:
            status = CHECK_UNSURE
        elif r != 1:
            return CHECK_WRONG, 0, 0
    for v in range(n):
        if used[v] == 0:
            return CHECK_WRONG, 0, 0
    boundary = 0
    cocircular = 0
    for e in range(m3):
        if e + _AHEAD < m3:
            g = H[e + _AHEAD]
            if 0 <= g < m3:
                _prefetch(H, g)
                _prefetch(T, g)
        if e + _AHEAD // 2 < m3:
            u = e + _AHEAD // 2
            g = H[u]
            if u < g < m3:  # (ids already checked in range)
                _prefetch(xy, T[u])
                _prefetch(xy, T[_pv(g)])
        f = H[e]
        if f < 0:
            if f != -1:
                return CHECK_WRONG, 0, 0
            boundary += 1
            continue
        if f >= m3 or H[f] != e or T[e] != T[_nx(f)] or T[_nx(e)] != T[f]:
            return CHECK_WRONG, 0, 0
        if f < e:
            continue
        if changed[e // 3] == 0 and changed[f // 3] == 0:
            s = signs_ref[e]
            if s == 0:
                cocircular += 1
                continue
            if s == -1:
                continue
        a, b, c, d = T[e], T[_nx(e)], T[_pv(e)], T[_pv(f)]
        s = _incircle(xy[a, 0], xy[a, 1], xy[b, 0], xy[b, 1], xy[c, 0], xy[c, 1], xy[d, 0], xy[d, 1], work)
        if s == UNDECIDED:
            status = CHECK_UNSURE
        elif s == 0:
            cocircular += 1
        elif s > 0:
            return CHECK_WRONG, 0, 0
    return status, boundary, cocircular


# ---------------------------------------------------------------------------
# Point location and the sweep build (repair._insert, repair._build)


@njit(cache=True, nogil=True)
def walk(T, H, px, py, t, qx, qy, seed, max_steps):
    """Locate ``q`` by a stochastic visibility walk from triangle ``t``.

    Returns ``(status, halfedge, seed)``: status 0 inside triangle
    ``halfedge // 3``; 1 on the interior of half-edge ``halfedge``; 2 right of
    the boundary half-edge ``halfedge`` (outside); 3 a predicate was undecided;
    4 the step limit was hit; 5 on a vertex.
    """
    work = np.empty(64)
    came = -1
    for _ in range(max_steps):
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
            a = T[e]
            b = T[_nx(e)]
            o = orient2d_nb_ws(px[a], py[a], px[b], py[b], qx, qy, work)
            if o == UNDECIDED:
                return 3, e, seed
            if o < 0:
                tw = H[e]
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


@njit(cache=True, nogil=True)
def sweep(order, px, py, T, H):
    """x-sorted sweep triangulation of the points ``order`` (lexicographically sorted).

    Each point is joined to every hull edge it sees strictly. Returns the
    number of triangles, -1 when an orientation was undecided (use the
    Python sweep), or -2 when all points are collinear.
    """
    work = np.empty(64)
    n = order.shape[0]
    nv = px.shape[0]
    hnext = np.full(nv, -1, np.int64)
    hprev = np.full(nv, -1, np.int64)
    hedge = np.full(nv, -1, np.int64)  # boundary half-edge v -> hnext[v]
    a0 = order[0]
    a1 = order[1]
    k = 2
    o = 0
    while k < n:
        o = orient2d_nb_ws(px[a0], py[a0], px[a1], py[a1], px[order[k]], py[order[k]], work)
        if o == UNDECIDED:
            return -1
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
            T[3 * m] = u
            T[3 * m + 1] = v
        else:
            T[3 * m] = v
            T[3 * m + 1] = u
        T[3 * m + 2] = apex
        m += 1
    # Twins between consecutive fan triangles and the hull links.
    for i in range(k - 1):
        base = 3 * i
        # half-edges: base: chain edge, base+1: second -> apex, base+2: apex -> first
        if i + 1 < k - 1:
            nb = 3 * (i + 1)
            if o > 0:
                # (u, v, apex): v -> apex at base+1; next triangle (v, w, apex): apex -> v at nb+2
                H[base + 1] = nb + 2
                H[nb + 2] = base + 1
            else:
                # (v, u, apex): apex -> v at base+2; next (w, v, apex): v -> apex at nb+1
                H[base + 2] = nb + 1
                H[nb + 1] = base + 2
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
        hedge[first] = 3 * 0 + 1
        hnext[apex] = order[k - 1]
        hedge[apex] = 3 * (k - 2) + 2
    for i in range(k + 1):
        v = order[i]
        hprev[hnext[v]] = v
    q = apex
    for idx in range(k + 1, n):
        p = order[idx]
        # Forward from q while the hull edge v -> hnext[v] sees p strictly.
        f = q
        while True:
            w = hnext[f]
            s = orient2d_nb_ws(px[f], py[f], px[w], py[w], px[p], py[p], work)
            if s == UNDECIDED:
                return -1
            if s >= 0:
                break
            f = w
        bk = q
        while True:
            w = hprev[bk]
            s = orient2d_nb_ws(px[w], py[w], px[bk], py[bk], px[p], py[p], work)
            if s == UNDECIDED:
                return -1
            if s >= 0:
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
            T[base] = v
            T[base + 1] = u
            T[base + 2] = p
            H[base] = e
            H[e] = base
            if prev_spoke >= 0:
                # this triangle's u -> p (base + 1) twins the previous p -> u
                H[base + 1] = prev_spoke
                H[prev_spoke] = base + 1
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
    return m


# ---------------------------------------------------------------------------
# Statistics of a repair that inserted points or filled the hull (repair._stats_in_place)


@njit(cache=True, nogil=True)
def stats_in_place(T, H, keep, tris_in, n):
    """``source_triangles`` and ``edges_changed`` in one pass (input triangles kept their slots).

    A slot that still holds its input triangle's vertex set is its own source;
    the other output triangles are looked up among the changed input triangles
    (a hash table of sorted vertex triples). An edge of a changed triangle is
    an input edge when its other triangle is unchanged or when a changed input
    triangle had it (a hash set of edge keys).
    """
    m_in = tris_in.shape[0]
    m = keep.shape[0]
    same = np.zeros(m, np.bool_)
    n_changed = 0
    for s in range(m_in):
        a, b, c = T[3 * s], T[3 * s + 1], T[3 * s + 2]
        x, y, z = tris_in[s, 0], tris_in[s, 1], tris_in[s, 2]
        same[s] = (a == x or a == y or a == z) and (b == x or b == y or b == z) and (c == x or c == y or c == z)
        if not same[s]:
            n_changed += 1
    size = 16
    while size < 2 * n_changed + 16:
        size *= 2
    mask = size - 1
    tval = np.full(size, -1, np.int64)  # input slot ids, keyed by their sorted vertex triple
    esize = 16
    while esize < 4 * n_changed + 16:  # a triangulation has about 1.5 edges per triangle
        esize *= 2
    emask = esize - 1
    ekey = np.full(esize, -1, np.int64)
    for s in range(m_in):
        if same[s]:
            continue
        x, y, z = tris_in[s, 0], tris_in[s, 1], tris_in[s, 2]
        lo = min(x, min(y, z))
        hi = max(x, max(y, z))
        i = _hash_slot((lo * n + (x + y + z - lo - hi)) * 31 + hi, mask)
        while tval[i] >= 0:
            i = (i + 1) & mask
        tval[i] = s
        for k in range(3):
            u = tris_in[s, k]
            v = tris_in[s, (k + 1) % 3]
            key = min(u, v) * n + max(u, v)
            j = _hash_slot(key, emask)
            while ekey[j] >= 0 and ekey[j] != key:
                j = (j + 1) & emask
            ekey[j] = key
    n_out = 0
    for s in range(m):
        if keep[s]:
            n_out += 1
    src = np.full(n_out, -1, np.int64)
    changed_edges = 0
    r = 0
    for s in range(m):
        if not keep[s]:
            continue
        if s < m_in and same[s]:
            src[r] = s
            r += 1
            continue
        a, b, c = T[3 * s], T[3 * s + 1], T[3 * s + 2]
        lo = min(a, min(b, c))
        hi = max(a, max(b, c))
        mid = a + b + c - lo - hi
        i = _hash_slot((lo * n + mid) * 31 + hi, mask)
        while tval[i] >= 0:
            t = tval[i]
            x, y, z = tris_in[t, 0], tris_in[t, 1], tris_in[t, 2]
            xl = min(x, min(y, z))
            xh = max(x, max(y, z))
            if xl == lo and xh == hi and x + y + z - xl - xh == mid:
                if src[r] < 0 or t < src[r]:
                    src[r] = t
            i = (i + 1) & mask
        r += 1
        for x in range(3 * s, 3 * s + 3):
            y = H[x]
            if y >= 0:
                ty = y // 3
                if ty < m_in and same[ty]:
                    continue  # shared with an unchanged input triangle
                if keep[ty] and y < x:
                    continue  # counted from its twin
            u = T[x]
            v = T[x - 2 if x % 3 == 2 else x + 1]
            key = min(u, v) * n + max(u, v)
            j = _hash_slot(key, emask)
            found = False
            while ekey[j] >= 0:
                if ekey[j] == key:
                    found = True
                    break
                j = (j + 1) & emask
            if not found:
                changed_edges += 1
    return src, changed_edges
