"""What each task of the distributed verify does to its partition: the functions that run on the workers.

Each reads its own rows of a :class:`~delcheck.distributed.readers.MeshSource`
(or the pieces other tasks sent it) and returns pieces for the shuffles or
small results; none returns more than its findings. They are private to the
package: :mod:`delcheck.distributed.passes` submits them, pass by pass.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from .. import validity
from .._star import angle_deg, angle_excess_rows
from ..check import edge_midpoints, invalid_lines
from ..engine import core
from ..mesh import duplicate_groups, edge_endpoints, next_halfedge, opposite_vertices, prev_halfedge
from ..predicates import incircle, incircle_batch, indiametral, orient2d, orient2d_batch
from .readers import MeshSource


def _scan_points(source: MeshSource, start: int, stop: int):
    xy, z = source.points(start, stop)
    bad = start + np.flatnonzero(~np.isfinite(xy).all(axis=1))
    flat_z = None
    if z is not None and len(z):
        flat_z = (float(z[0]), bool(np.all(z == z[0])))
    return bad, flat_z


def _repeating(t: np.ndarray, start: int) -> np.ndarray:
    """Ids of the triangles ``t`` (the rows from ``start``) that repeat a vertex."""
    return start + np.flatnonzero((t[:, 0] == t[:, 1]) | (t[:, 1] == t[:, 2]) | (t[:, 0] == t[:, 2]))


def _scan_triangles(source: MeshSource, start: int, stop: int, n: int):
    t = source.triangles(start, stop)
    return start + np.flatnonzero(((t < 0) | (t >= n)).any(axis=1)), _repeating(t, start)


def _mix(a: np.ndarray, b: np.ndarray | None = None) -> np.ndarray:
    """A 64-bit hash of integer keys (one or two columns), to spread them over buckets."""
    with np.errstate(over="ignore"):
        h = a.astype(np.uint64) * np.uint64(0x9E3779B97F4A7C15)
        if b is not None:
            h ^= b.astype(np.uint64) * np.uint64(0xC2B2AE3D27D4EB4F)
        return h ^ (h >> np.uint64(29))


def _split(bucket: np.ndarray, k: int, *columns: np.ndarray) -> tuple:
    """The rows of ``columns`` by ``bucket`` (0 <= bucket < k), in their order within each: k pieces."""
    if k <= 1 << 16:
        bucket = bucket.astype(np.uint16)  # numpy's stable sort of 16-bit keys is a radix sort
    order = np.argsort(bucket, kind="stable")
    cuts = np.searchsorted(bucket[order], np.arange(1, k, dtype=bucket.dtype))
    parts = [np.split(c[order], cuts) for c in columns]
    return tuple(tuple(p[j] for p in parts) for j in range(k))


def _map_ids(ids: np.ndarray, old: np.ndarray, new: np.ndarray) -> np.ndarray:
    """``ids`` with each of the sorted ``old`` ids replaced by its ``new`` id (in place)."""
    if len(old) and ids.size:
        at = np.minimum(np.searchsorted(old, ids), len(old) - 1)
        hit = old[at] == ids
        ids[hit] = new[at[hit]]
    return ids


class _Merged:
    """A source read with its repeated points merged (``merge_duplicates``): the ids of the
    triangles and lines it reads are mapped to the lowest id of their coordinates, as
    :func:`delcheck.validity.validate` maps them."""

    def __init__(self, source: MeshSource, merged: np.ndarray, representative: np.ndarray):
        self.source, self.merged, self.representative = source, merged, representative

    def points(self, start: int, stop: int):
        return self.source.points(start, stop)

    def triangles(self, start: int, stop: int) -> np.ndarray:
        return _map_ids(self.source.triangles(start, stop), self.merged, self.representative)

    def lines(self, start: int, stop: int) -> np.ndarray:
        return _map_ids(self.source.lines(start, stop), self.merged, self.representative)


def _by_range(ids: np.ndarray, bounds: np.ndarray) -> np.ndarray:
    """The point range (``bounds``: their starts, then n) of each vertex id."""
    return np.searchsorted(bounds, ids, side="right") - 1


def _sizes(pieces) -> np.ndarray:
    """The number of rows of each piece (a piece: an array, or a tuple of arrays of one length)."""
    return np.array([len(p[0]) if isinstance(p, tuple) else len(p) for p in pieces], dtype=np.int64)


def _points_by_bits(xy: np.ndarray, start: int, k: int) -> tuple:
    """The points ``start:`` (ids, xy) in k pieces by a hash of their exact coordinates."""
    bits = (xy + 0.0).view(np.uint64)  # + 0.0: -0.0 is 0.0, as == says
    bucket = (_mix(bits[:, 0], bits[:, 1]) % np.uint64(k)).astype(np.int64)
    return _split(bucket, k, np.arange(start, start + len(xy), dtype=np.int64), xy)


def _bits_of_range(source: MeshSource, start: int, stop: int, k: int) -> tuple:
    """:func:`_points_by_bits` of the points ``start:stop``."""
    return _points_by_bits(source.points(start, stop)[0], start, k)


def _repeated_points(*pieces) -> list[np.ndarray]:
    """Groups (ids, increasing) of points with identical coordinates, among the pieces of one bucket."""
    ids = np.concatenate([p[0] for p in pieces])  # increasing: pieces come in point order
    xy = np.concatenate([p[1] for p in pieces]).reshape(-1, 2)
    group = duplicate_groups(xy)
    repeated = np.flatnonzero(group != np.arange(len(group)))
    if not len(repeated):
        return []
    members = np.flatnonzero(_member(group, np.unique(group[repeated])))
    members = members[np.lexsort((members, group[members]))]
    cuts = np.flatnonzero(np.diff(group[members])) + 1
    return [ids[g] for g in np.split(members, cuts)]


def _unique_ids(ids: np.ndarray) -> np.ndarray:
    """``np.unique`` of vertex ids, by marking a table when their range is small (a partition's usually is)."""
    if len(ids) == 0:
        return ids
    lo, hi = int(ids.min()), int(ids.max())
    if hi - lo > 16 * len(ids):
        return np.unique(ids)
    seen = np.zeros(hi - lo + 1, dtype=bool)
    seen[ids - lo] = True
    return lo + np.flatnonzero(seen)


def _requests(source: MeshSource, start: int, stop: int, bounds: np.ndarray, merged: bool) -> tuple:
    """The vertex ids triangles ``start:stop`` use (sorted, unique), split by the point ranges ``bounds``:
    ``(sizes of the pieces, triangles repeating a vertex)``, then the pieces. (A triangle repeats a
    vertex here only when ``merged`` points made it so: the scan stopped at the others.)"""
    t = source.triangles(start, stop)
    repeated = _repeating(t, start) if merged else t[:0, 0]
    used = _unique_ids(t.reshape(-1))
    pieces = np.split(used, np.searchsorted(used, bounds[1:-1]))
    return ((_sizes(pieces), repeated), *pieces)


def _answer(source: MeshSource, start: int, stop: int, k: int, *requests: np.ndarray) -> tuple:
    """One point range, read once: its unused ids; its points by exact bits (k pieces, :func:`_points_by_bits`);
    then the join: for each triangle partition's ask the coordinates and whether another partition uses the
    vertex too (only edges between two such vertices can be in both)."""
    xy, _ = source.points(start, stop)
    users = np.zeros(stop - start, dtype=np.uint8)
    for r in requests:
        users[r - start] = np.minimum(users[r - start], 1) + 1  # 2: "more than one"
    return (
        start + np.flatnonzero(users == 0),
        *(_points_by_bits(xy, start, k) if k else ()),
        *((xy[r - start], users[r - start] > 1) for r in requests),
    )


def _orient(a, b, c) -> np.ndarray:
    """:func:`~delcheck.predicates.orient2d`, through the compiled filter and exact stage when built."""
    return orient2d_batch(a, b, c) if core() is not None else orient2d(a, b, c)


def _incircle(a, b, c, d) -> np.ndarray:
    """:func:`~delcheck.predicates.incircle`, through the compiled filter and exact stage when built."""
    return incircle_batch(a, b, c, d) if core() is not None else incircle(a, b, c, d)


def _member(values: np.ndarray, members: np.ndarray) -> np.ndarray:
    """``np.isin(values, members)`` by binary search in the sorted unique ``members`` (no hashing)."""
    values = np.asarray(values)
    if len(members) == 0:
        return np.zeros(values.shape, dtype=bool)
    at = np.minimum(np.searchsorted(members, values), len(members) - 1)
    return members[at] == values


def _edge_keys(lo: np.ndarray, hi: np.ndarray, n: int) -> np.ndarray:
    return lo * np.int64(max(n, 1)) + hi


def _groups(key: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Stable order by ``key``, and the start and size of each run of equal keys in it."""
    order = np.argsort(key, kind="stable")
    k = key[order]
    first = np.flatnonzero(np.r_[True, k[1:] != k[:-1]]) if len(k) else np.zeros(0, dtype=np.int64)
    return order, first, np.diff(np.r_[first, len(k)])


@dataclass
class _EdgeResult:
    """What one partition (or bucket) of the edge pass found."""

    interior: int = 0
    cocircular: int = 0
    constrained: int = 0  # interior edges that are constraint lines (constrained mode: not tested)
    failing: tuple = ()  # (lo, hi, c, d, excess, midpoint)
    exempt: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int64))  # keys of failing rows to drop
    missing: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int64))  # constraint keys of no edge
    boundary: tuple = ()  # (he, start, end, p_start)
    non_gabriel: tuple = ()  # conforming mode: boundary edges (a, b, c, angle at c) with c inside their circle
    non_manifold: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int64))  # edge keys
    folded: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int64))


def _failing_rows(pa, pb, pc, pd, lo, hi, c, d) -> tuple:
    """The report's rows of the non-Delaunay edges ``lo``-``hi`` (half-edge ``a -> b`` with ``c``, twin with ``d``)."""
    return (
        lo,
        hi,
        np.minimum(c, d),
        np.maximum(c, d),
        angle_excess_rows(pa, pb, pc, pd),
        edge_midpoints(np.concatenate([pa, pb]), np.arange(len(lo)), len(lo) + np.arange(len(lo))),
    )


def _test_pairs(pa, pb, pc, pd, lo, hi, c, d, exempt: np.ndarray | None = None) -> tuple[np.ndarray, tuple]:
    """The exact in-circle signs of interior edges, and the rows of those failing (but ``exempt`` ones)."""
    sign = _incircle(pa, pb, pc, pd)
    fail = sign > 0
    if exempt is not None:
        fail &= ~exempt
    f = np.flatnonzero(fail)
    return sign, _failing_rows(pa[f], pb[f], pc[f], pd[f], lo[f], hi[f], c[f], d[f])


def _joined_points(t: np.ndarray, answers: tuple) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The partition's vertex ids (sorted, as :func:`_requests` asked), their coordinates, whether they are
    shared with another partition, and ``t`` in local ids."""
    ids = _unique_ids(t.reshape(-1))
    points = np.concatenate([np.asarray(xy).reshape(-1, 2) for xy, _ in answers])
    shared = np.concatenate([np.asarray(s, dtype=bool) for _, s in answers])
    if len(ids) and int(ids[-1]) - int(ids[0]) <= 16 * len(ids):  # a table beats a binary search
        local = np.empty(int(ids[-1]) - int(ids[0]) + 1, dtype=np.int64)
        local[ids - ids[0]] = np.arange(len(ids))
        return ids, points, shared, local[t - ids[0]]
    return ids, points, shared, np.searchsorted(ids, t)


def _local_edges(source: MeshSource, start: int, stop: int, bounds: np.ndarray, ship_all: bool, *answers) -> tuple:
    """Orient the triangles ``start:stop`` exactly, pair and test their edges found twice here, and emit the rest.

    ``answers`` are the join's (:func:`_answer`), one per point range this
    partition uses. Returns ``(zero, clockwise)``, an :class:`_EdgeResult` of
    the edges paired here (their failing rows; the counts of those no other
    partition can hold), the sizes of the pieces, then one piece per bucket
    (the point range of the edge's lower vertex): the half-edges whose edge occurs
    once here (``he, a, b, c`` and the three points), and the keys of the
    edges paired here that another partition may hold too (between two
    shared vertices; all of them when ``ship_all``, for the constraint lines),
    with their count and sign, so a bucket sees every such edge's total
    count (more than 2: non-manifold) and counts it once.
    """
    n = int(bounds[-1])
    t = source.triangles(start, stop)
    ids, points, shared, local_t = _joined_points(t, answers)
    fast = _compiled_check(points, local_t)
    if fast is not None:
        return _local_edges_compiled(start, bounds, t, ids, points, local_t, shared | ship_all, *fast)
    xy = points[local_t.reshape(-1)].reshape(-1, 3, 2)
    del points, local_t
    orientation = _orient(xy[:, 0], xy[:, 1], xy[:, 2])
    zero = start + np.flatnonzero(orientation == 0)
    cw = np.flatnonzero(orientation < 0)
    t[cw, 1], t[cw, 2] = t[cw, 2], t[cw, 1].copy()
    xy[cw, 1], xy[cw, 2] = xy[cw, 2], xy[cw, 1].copy()
    local_he = np.arange(3 * len(t), dtype=np.int64)
    nxt, prv = next_halfedge(local_he), prev_halfedge(local_he)
    a = t.reshape(-1)
    b, c = a[nxt], a[prv]
    lo, hi = np.minimum(a, b), np.maximum(a, b)
    key = _edge_keys(lo, hi, n)
    order, first, size = _groups(key)
    # Pairs found here (in half-edge order: e1 < e2, as mesh.pair_halfedges), tested here.
    pairs = size[size > 1] == 2
    e1, e2 = order[first[size == 2]], order[first[size == 2] + 1]
    opposite = a[e1] == b[e2]
    i1, i2 = e1[opposite], e2[opposite]
    p = xy.reshape(-1, 2)
    sign, failing = _test_pairs(p[i1], p[nxt[i1]], p[prv[i1]], p[prv[i2]], lo[i1], hi[i1], c[i1], c[i2])
    single = order[first[size == 1]]
    claimed = order[first[size > 1]]
    claimed_sign = np.zeros(len(claimed), dtype=np.int8)
    claimed_sign[np.flatnonzero(pairs)[opposite]] = sign
    claimed_count = np.minimum(size[size > 1], 3).astype(np.uint8)  # 3: "more than 2"
    ship = ship_all | _shared_edge(shared, ids, a[claimed], b[claimed])
    kept = ~ship & (claimed_count == 2)
    local = _EdgeResult(
        interior=int(np.count_nonzero(kept)),
        cocircular=int(np.count_nonzero(kept & (claimed_sign == 0))),
        failing=failing,
        non_manifold=key[order[first[size > 2]]],
        folded=key[e1[~opposite]],
    )
    singles = _emit_singles(bounds, start, a, p.__getitem__, single)
    shipped = claimed[ship]
    claims = _emit_claims(bounds, lo[shipped], key[shipped], claimed_count[ship], claimed_sign[ship])
    return _emitted((zero, start + cw), local, singles, claims)


def _head(emitted: tuple) -> tuple:
    """The partition's own results and the pieces' sizes, of what :func:`_local_edges` returned."""
    return emitted[:3]


def _emitted(orientation: tuple, local: _EdgeResult, singles: tuple, claims: tuple) -> tuple:
    """What :func:`_local_edges` returns: the partition's own results, the pieces' sizes, the pieces."""
    pieces = list(zip(singles, claims))
    sizes = np.array([len(s[0]) + len(c[0]) for s, c in pieces], dtype=np.int64)
    return (orientation, local, sizes, *pieces)


def _emit_singles(bounds: np.ndarray, start: int, a: np.ndarray, point_of: Callable, rows: np.ndarray) -> tuple:
    """Half-edges ``rows`` of a partition (``a``: its vertex per half-edge, ``point_of``: their points), by edge.

    Each carries its global id, ``a -> b``, the opposite ``c`` and the three
    points, so a bucket needs no coordinates of its own.
    """
    nxt, prv = next_halfedge(rows), prev_halfedge(rows)
    ra, rb = a[rows], a[nxt]
    bucket = _by_range(np.minimum(ra, rb), bounds)
    k = len(bounds) - 1
    return _split(bucket, k, 3 * start + rows, ra, rb, a[prv], point_of(rows), point_of(nxt), point_of(prv))


def _shared_edge(shared: np.ndarray, ids: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Whether each edge ``a``-``b`` joins two vertices that another partition uses too."""
    return shared[np.searchsorted(ids, a)] & shared[np.searchsorted(ids, b)]


def _emit_claims(bounds: np.ndarray, lo: np.ndarray, key: np.ndarray, count, sign) -> tuple:
    """The edges paired in a partition (key, count, in-circle sign), one piece per bucket (the range of ``lo``)."""
    return _split(_by_range(lo, bounds), len(bounds) - 1, key, count, sign)


def _compiled_check(points: np.ndarray, triangles: np.ndarray):
    """:func:`delcheck._fastcheck.check_arrays` of a partition: (halfedges, signs), or None for the numpy path.

    None without the extension, or when the partition has a clockwise or
    flat triangle, or an edge used more than twice or folded.
    """
    if core() is None:
        return None
    from .. import _fastcheck

    _, halfedges, signs = _fastcheck.check_arrays(points, triangles, parts=1)
    return None if halfedges is None else (halfedges, signs)


def _local_edges_compiled(start, bounds, t, ids, points, local_t, shared, halfedges, signs) -> tuple:
    """:func:`_local_edges` when the compiled pass paired the partition: every triangle counter-clockwise."""
    from .._fastcheck import UNDECIDED

    flat, local_flat = t.reshape(-1), local_t.reshape(-1)
    e = np.flatnonzero(halfedges > np.arange(len(halfedges)))  # each pair once, from its lower half-edge
    twin = halfedges[e]
    sign = signs[e]
    local_end, local_opposite = edge_endpoints(local_t)[1], opposite_vertices(local_t)  # no divisions by 3
    la, lb, lc, ld = local_flat[e], local_end[e], local_opposite[e], local_opposite[twin]
    del local_end, local_opposite
    undecided = np.flatnonzero(sign == UNDECIDED)
    if len(undecided):
        u = undecided
        sign[u] = _incircle(points[la[u]], points[lb[u]], points[lc[u]], points[ld[u]])
    a, b = ids[la], ids[lb]
    lo, hi = np.minimum(a, b), np.maximum(a, b)
    ship = shared[la] & shared[lb]
    f = np.flatnonzero(sign > 0)
    failing = _failing_rows(
        points[la[f]], points[lb[f]], points[lc[f]], points[ld[f]], lo[f], hi[f], ids[lc[f]], ids[ld[f]]
    )
    singles = _emit_singles(bounds, start, flat, lambda h: points[local_flat[h]], np.flatnonzero(halfedges < 0))
    n = int(bounds[-1])
    claims = _emit_claims(
        bounds,
        lo[ship],
        _edge_keys(lo[ship], hi[ship], n),
        np.full(np.count_nonzero(ship), 2, dtype=np.uint8),
        sign[ship],
    )
    kept = sign[~ship]
    local = _EdgeResult(interior=len(kept), cocircular=int(np.count_nonzero(kept == 0)), failing=failing)
    none = np.zeros(0, dtype=np.int64)
    return _emitted((none, none), local, singles, claims)


def _pair_across(n: int, pieces: list, constraint_pieces: list, conforming: bool = False) -> _EdgeResult:
    """One bucket: pair the half-edges no partition paired alone, count every edge, test the new pairs exactly.

    ``constraint_pieces`` are the keys of the constraint lines in this bucket:
    counted as constrained, reported when no edge has them, and not tested
    (but when ``conforming``, which also tests each boundary edge's Gabriel
    property, as :func:`delcheck.check.non_gabriel_boundary_edges`).
    """
    if not pieces:  # only constraint lines came here: none is an edge
        ids, xy = np.zeros(0, np.int64), np.zeros((0, 2))
        pieces = [((ids, ids, ids, ids, xy, xy, xy), (ids, ids.astype(np.uint8), ids.astype(np.int8)))]
    he, a, b, c = (np.concatenate([p[0][i] for p in pieces]) for i in range(4))
    pa, pb, pc = (np.concatenate([p[0][i] for p in pieces]).reshape(-1, 2) for i in range(4, 7))
    claimed, claimed_count, claimed_sign = (np.concatenate([p[1][i] for p in pieces]) for i in range(3))
    lo, hi = np.minimum(a, b), np.maximum(a, b)
    key = _edge_keys(lo, hi, n)
    # Pieces arrive in half-edge order, which the stable sort keeps (as mesh.pair_halfedges).
    order, first, size = _groups(key)
    group_key = key[order[first]]
    # The edges paired in a partition add their count to the half-edges of the same edge here.
    ckeys, where = np.unique(claimed, return_inverse=True)
    ctotal = np.bincount(where.reshape(-1), weights=claimed_count, minlength=len(ckeys)).astype(np.int64)
    extra = np.zeros(len(group_key), dtype=np.int64)
    hit = _member(group_key, ckeys)
    extra[hit] = ctotal[np.searchsorted(ckeys, group_key[hit])]
    total = size + extra
    claimed_twice = ckeys[(ctotal > 2) | (np.bincount(where.reshape(-1), minlength=len(ckeys)) > 1)]
    non_manifold = np.union1d(group_key[total > 2], claimed_twice)

    one = order[first[(size == 1) & (total == 1)]]
    pair = first[(size == 2) & (total == 2)]
    e1, e2 = order[pair], order[pair + 1]
    opposite = a[e1] == b[e2]
    i1, i2 = e1[opposite], e2[opposite]
    constraints = np.unique(np.concatenate([np.asarray(k, dtype=np.int64) for k in constraint_pieces] or [key[:0]]))
    fixed = _member(key[i1], constraints)
    local_pair = claimed_count == 2
    claimed_fixed = _member(claimed[local_pair], constraints)
    constrained = int(np.count_nonzero(fixed) + np.count_nonzero(claimed_fixed))
    if conforming:  # the constraint edges are tested too
        fixed, claimed_fixed = np.zeros_like(fixed), np.zeros_like(claimed_fixed)
    sign, failing = _test_pairs(pa[i1], pb[i1], pc[i1], pc[i2], lo[i1], hi[i1], c[i1], c[i2], exempt=fixed)
    # Every interior edge is counted here, once: the pairs made here and those claimed by one partition.
    checked_signs = np.concatenate([sign[~fixed], claimed_sign[local_pair][~claimed_fixed]])
    exempt = claimed[local_pair][claimed_fixed & (claimed_sign[local_pair] > 0)]
    non_gabriel: tuple = ()
    if conforming:
        g = np.flatnonzero(indiametral(pa[one], pb[one], pc[one]) > 0)
        q = len(g)
        corners = np.concatenate([pc[one][g], pa[one][g], pb[one][g]])
        angle = angle_deg(corners, np.arange(q), q + np.arange(q), 2 * q + np.arange(q))
        non_gabriel = (a[one][g], b[one][g], c[one][g], angle)
    return _EdgeResult(
        interior=len(checked_signs),
        cocircular=int(np.count_nonzero(checked_signs == 0)),
        constrained=constrained,
        failing=failing,
        exempt=exempt,
        missing=constraints[~(_member(constraints, ckeys) | _member(constraints, group_key))],
        boundary=(he[one], a[one], b[one], pa[one]),
        non_gabriel=non_gabriel,
        non_manifold=non_manifold,
        folded=key[e1[~opposite]],
    )


def _constraint_keys(source: MeshSource, start: int, stop: int, bounds: np.ndarray, duplicates: np.ndarray) -> tuple:
    """Edge keys of the constraint lines ``start:stop``, copies mapped to their stand-ins: the pieces' sizes,
    then one piece per bucket (the point range of the lower vertex)."""
    n = int(bounds[-1])
    segments = _map_ids(source.lines(start, stop), duplicates[:, 0], duplicates[:, 1])  # copies sorted
    lo = segments.min(axis=1)
    key, first = np.unique(_edge_keys(lo, segments.max(axis=1), n), return_index=True)
    pieces = [piece[0] for piece in _split(_by_range(lo[first], bounds), len(bounds) - 1, key)]
    return (_sizes(pieces), *pieces)


def _quality_part(raw: MeshSource, merged: _Merged | None, start: int, stop: int, gates: dict, *answers):
    """:func:`delcheck.quality.assess` of the triangles ``start:stop``, its rows in the mesh's ids.

    With ``merged`` (``merge_duplicates``) the join asked for their points as
    it reads them; the rows name them as ``raw`` reads them, as in memory.
    """
    from ..quality import assess

    t = raw.triangles(start, stop)
    asked = t if merged is None else merged.triangles(start, stop)
    _, points, _, local = _joined_points(asked, answers)
    part = assess(points, local, **gates)
    for row in part.worst + part.failing:
        row["vertices"] = t[row["triangle"]].tolist()
        row["triangle"] += start
    part.failing_ids = part.failing_ids[:0]  # the count is enough: the client stays small
    return part


def _scan_lines(source: MeshSource, start: int, stop: int, n: int) -> int:
    """How many constraint lines ``start:stop`` are not segments between two of the ``n`` vertices."""
    return len(invalid_lines(source.lines(start, stop), n))


def _triangles_with_edges(source: MeshSource, start: int, stop: int, n: int, non_manifold, folded):
    """Ids of the triangles ``start:stop`` with an edge of key in ``non_manifold``, and in ``folded``."""
    t = source.triangles(start, stop)
    a, b = t, t[:, [1, 2, 0]]
    key = _edge_keys(np.minimum(a, b), np.maximum(a, b), n)
    return (
        start + np.flatnonzero(_member(key, non_manifold).any(axis=1)),
        start + np.flatnonzero(_member(key, folded).any(axis=1)),
    )


def _triangles_at(source: MeshSource, start: int, stop: int, vertices: np.ndarray, cw: np.ndarray):
    """Ids and counter-clockwise vertices of the triangles ``start:stop`` that use one of ``vertices``."""
    t = source.triangles(start, stop)
    hit = np.flatnonzero(_member(t, vertices).any(axis=1))
    t = t[hit]
    ids = start + hit
    flip = _member(ids, cw)
    t[flip, 1], t[flip, 2] = t[flip, 2], t[flip, 1].copy()
    return ids, t


def _hull_part(source: MeshSource, start: int, stop: int, copies: np.ndarray):
    xy, _ = source.points(start, stop)
    ids = np.arange(start, stop, dtype=np.int64)
    keep = ~_member(ids, copies)
    return _hull_merge((ids[keep], xy[keep]))


def _hull_merge(*parts):
    ids = np.concatenate([p[0] for p in parts])
    xy = np.concatenate([p[1] for p in parts]).reshape(-1, 2)
    corners = validity.convex_hull(xy)
    return ids[corners], xy[corners]
