"""``verify`` on a Dask cluster: the same report as :func:`delcheck.check.verify`, from partitions.

The client reads the file's header (:func:`~delcheck.distributed.readers.open_source`)
and builds task graphs; workers read row ranges and return small results.
The passes mirror :func:`delcheck.validity.validate`, which stops at the first
kind of error, so each pass runs only when the ones before it found none:

1. scan: non-finite coordinates, the z range (planar or height field), vertex
   ids out of range, triangles repeating a vertex, bad constraint lines;
2. points: a shuffle on the exact coordinate bits finds repeated points; the
   join of coordinates to triangles is a shuffle too: each triangle range
   asks each point range for the vertex ids it uses, and each point range
   answers from one read of its rows (the ids nobody asks for are unused);
3. edges: each triangle partition takes its answers, orients its triangles
   exactly, pairs the edges it holds twice and tests them with the exact
   in-circle predicate (most edges: partitions of a mesh file are mostly
   contiguous patches); the other half-edges, with their points, and the
   paired edges another partition may hold too are shuffled by undirected
   edge (1: boundary, 2 in opposite directions: an interior edge, tested
   there; 2 in the same direction: a fold; more, with the partitions'
   counts: non-manifold), with the constraint lines' keys;
4. the boundary half-edges (a small set for a terrain) come to the client,
   which runs :func:`delcheck.validity.check_boundary_loops` on them; the
   convex hull, when needed, is a tree reduction of per-partition hulls.
"""

from __future__ import annotations

import operator
import time
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from .. import validity
from .._star import angle_deg, angle_excess_rows
from ..check import (
    MODES,
    conclude,
    edge_midpoints,
    invalid_constraints_finding,
    invalid_lines,
    non_gabriel_rows,
    record_coverage,
    record_missing_constraints,
    record_non_gabriel,
)
from ..engine import core
from ..errors import ClusterError, UsageError
from ..findings import ERROR, INFO, Finding
from ..mesh import duplicate_groups, edge_endpoints, next_halfedge, opposite_vertices, prev_halfedge
from ..predicates import incircle, incircle_batch, indiametral, orient2d, orient2d_batch
from ..report import Report
from .readers import MeshSource, open_source

__all__ = ["verify", "POINTS_PER_PARTITION", "TRIANGLES_PER_PARTITION", "LINES_PER_PARTITION", "POINTS_PER_BITS_BUCKET"]

POINTS_PER_PARTITION = 2_000_000
# Repeated points are found in buckets of about this many points: few enough buckets that the
# all-to-all shuffle on exact bits stays a small graph (ranges x buckets pieces), small enough
# for one worker to sort.
POINTS_PER_BITS_BUCKET = 8_000_000
# An edge goes to the bucket of its lower vertex id, in ranges of this many ids (about 6 half-edges each).
POINTS_PER_EDGE_BUCKET = 250_000
TRIANGLES_PER_PARTITION = 1_000_000
LINES_PER_PARTITION = 4_000_000

Progress = Callable[[str, int, int], None]


# ---------------------------------------------------------------------------
# Worker functions: each reads its own rows; none returns more than its findings.


def _ranges(total: int, size: int) -> list[tuple[int, int]]:
    return [(s, min(s + size, total)) for s in range(0, total, size)] or [(0, 0)]


def _scan_points(source: MeshSource, start: int, stop: int):
    xy, z = source.points(start, stop)
    bad = start + np.flatnonzero(~np.isfinite(xy).all(axis=1))
    flat_z = None
    if z is not None and len(z):
        flat_z = (float(z[0]), bool(np.all(z == z[0])))
    return bad, flat_z


def _scan_triangles(source: MeshSource, start: int, stop: int, n: int):
    t = source.triangles(start, stop)
    out = start + np.flatnonzero(((t < 0) | (t >= n)).any(axis=1))
    repeated = start + np.flatnonzero((t[:, 0] == t[:, 1]) | (t[:, 1] == t[:, 2]) | (t[:, 0] == t[:, 2]))
    return out, repeated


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


def _requests(source: MeshSource, start: int, stop: int, bounds: np.ndarray) -> tuple:
    """The vertex ids triangles ``start:stop`` use (sorted, unique), split by the point ranges ``bounds``:
    ``(sizes of the pieces, triangles repeating a vertex)``, then the pieces. (A triangle repeats a
    vertex here only when merged points made it so: the scan stopped at the others.)"""
    t = source.triangles(start, stop)
    repeated = start + np.flatnonzero((t[:, 0] == t[:, 1]) | (t[:, 1] == t[:, 2]) | (t[:, 0] == t[:, 2]))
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


def _quality_part(raw: MeshSource, lookup: MeshSource, start: int, stop: int, gates: dict, *answers):
    """:func:`delcheck.quality.assess` of the triangles ``start:stop``, its rows in the mesh's ids.

    ``lookup`` reads them as the join asked for their points (merged, with
    ``merge_duplicates``); the rows name them as ``raw`` reads them, as in memory.
    """
    from ..quality import assess

    t = raw.triangles(start, stop)
    _, points, _, local = _joined_points(lookup.triangles(start, stop), answers)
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


# ---------------------------------------------------------------------------
# Client side


def _wait(client, futures: list, progress: Progress | None, label: str) -> list:
    """The results of ``futures``, reporting each completed one."""
    from distributed import as_completed

    if progress is not None:
        progress(label, 0, len(futures))
        for done, _ in enumerate(as_completed(futures), 1):
            progress(label, done, len(futures))
    return client.gather(futures)


class _Tasks:
    """Tasks on the cluster, as futures: results stay on the workers until a later task or the client takes them."""

    def __init__(self, client):
        self.client = client

    def map(self, function: Callable, arguments: list[tuple]) -> list:
        return [self.client.submit(function, *args, pure=False) for args in arguments]

    def part(self, future, index: int):
        """The element ``index`` of a task's tuple, as a task: only that piece moves to whoever takes it."""
        return self.client.submit(operator.getitem, future, index, pure=False)

    def route(self, emitted: list, sizes: list[np.ndarray], first: int) -> list[list]:
        """The shuffle: for each bucket j, the futures of the pieces ``emitted[i][first + j]`` that are not
        empty (by ``sizes[i][j]``), in partition order. Empty pieces make no task, so a mesh whose
        partitions are spatial patches makes about one piece per partition, not one per pair."""
        k = len(sizes[0]) if sizes else 0
        return [[self.part(e, first + j) for e, size in zip(emitted, sizes) if size[j]] for j in range(k)]


def _cluster_failures() -> tuple[type[BaseException], ...]:
    """Dask's errors for a run the cluster could not finish (a worker killed, a result lost, a comm closed)."""
    from distributed import KilledWorker
    from distributed.client import FutureCancelledError
    from distributed.comm.core import CommClosedError

    return KilledWorker, FutureCancelledError, CommClosedError


def _sorted_ids(parts) -> np.ndarray:
    return np.sort(np.concatenate([np.asarray(p, dtype=np.int64) for p in parts])) if parts else np.zeros(0, np.int64)


class _Invalid(Exception):
    """A pass found what makes the mesh no triangulation: the report is complete as it stands."""


@dataclass
class _Points:
    """What the points pass found: the unused points, the copies, and the join's coordinates (persisted)."""

    unused: np.ndarray
    duplicates: np.ndarray  # (copy, stand-in) rows, by copy
    answers: list  # per triangle range: the join's answers (futures) from the point ranges it uses, in order
    stand_for_others: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int64))  # copies or merged ids


class _Verify:
    """One distributed verify: the source, its partitions, the report, and the passes that fill it."""

    def __init__(
        self, client, source: MeshSource, report: Report, progress, sizes: tuple[int, int, int, int], merge: bool
    ):
        self.client, self.source, self.report, self.progress, self.merge = client, source, report, progress, merge
        self.tasks = _Tasks(client)
        self.n = source.n_points
        self.point_ranges = _ranges(self.n, sizes[0])
        self.triangle_ranges = _ranges(source.n_triangles, sizes[1])
        self.line_ranges = _ranges(source.n_lines, sizes[2]) if report.mode != "delaunay" and source.n_lines else []
        self.points_per_bucket = sizes[3]
        self.bounds = np.array([s for s, _ in self.point_ranges] + [self.n], dtype=np.int64)
        # The edge buckets: vertex id ranges of at most POINTS_PER_EDGE_BUCKET, so that a bucket stays small
        # even when a file's triangles come in random order and every half-edge is shuffled.
        step = min(sizes[0], POINTS_PER_EDGE_BUCKET)
        self.edge_bounds = np.array([*range(0, self.n, step), self.n] if self.n else [0, 0], dtype=np.int64)
        (self.src,) = client.scatter([source], broadcast=True, hash=False)  # once, not with every task
        self.raw_src = self.src  # the file as it is (self.src may read it through a merge)
        self.keep_answers = False  # the quality pass takes the join's answers after the edge pass
        self.constraint_error: Finding | None = None

    def run(self, function: Callable, arguments: list[tuple], label: str, progress: bool = True) -> list:
        """``function(*args)`` for each of ``arguments`` on the cluster: the results."""
        return _wait(self.client, self.tasks.map(function, arguments), self.progress if progress else None, label)

    def stop(self, finding: Finding | None = None) -> None:
        """End at an error, as :func:`delcheck.validity.validate` does; the line-cell check comes after it."""
        if finding is not None:
            self.report.findings.append(finding)
        if self.constraint_error is not None:
            self.report.findings.append(self.constraint_error)
        raise _Invalid

    def scan(self) -> None:
        """Pass 1: non-finite points, the projection, vertex ids out of range, repeated ids, bad line cells."""
        src, n, report, findings = self.src, self.n, self.report, self.report.findings
        tasks = self.tasks
        futures = (
            tasks.map(_scan_points, [(src, s, e) for s, e in self.point_ranges])
            + tasks.map(_scan_triangles, [(src, s, e, n) for s, e in self.triangle_ranges])
            + tasks.map(_scan_lines, [(src, s, e, n) for s, e in self.line_ranges])
        )
        scans = _wait(self.client, futures, self.progress, "scan")
        k, t = len(self.point_ranges), len(self.triangle_ranges)
        point_scans, triangle_scans, bad_lines = scans[:k], scans[k : k + t], sum(scans[k + t :])
        if self.source.has_z:
            flat = [z for _, z in point_scans if z is not None]
            same = not flat or all(ok and z0 == flat[0][0] for z0, ok in flat)
            report.projection = "planar" if same else "height_field"
        if report.projection == "height_field":
            findings.append(
                Finding.make("height_field", INFO, "3D height field (terrain): checked in its xy projection")
            )
        if bad_lines:
            self.constraint_error = invalid_constraints_finding(bad_lines, n)
        bad = _sorted_ids([b for b, _ in point_scans])
        if len(bad):
            findings.append(validity.nonfinite_finding(bad))
        if report.triangles == 0:
            self.stop(validity.no_triangles_finding())
        out = _sorted_ids([o for o, _ in triangle_scans])
        if len(out):
            findings.append(validity.out_of_range_finding(out, n))
        if any(f.severity == ERROR for f in findings):
            self.stop()
        repeated = _sorted_ids([r for _, r in triangle_scans])
        if len(repeated) and not self.merge:  # merging: after the merge, as validate tests them
            self.stop(validity.repeated_index_finding(repeated))

    def points(self) -> _Points:
        """Pass 2: repeated points (a shuffle on the exact bits), and the join of coordinates to triangles.

        Each triangle range asks the point ranges it uses for their vertex ids
        (:func:`_requests`); each point range reads its rows once and answers
        every ask (:func:`_answer`), which also finds its unused points. The
        answers stay on the workers for the edge pass.
        """
        tasks, bounds, k = self.tasks, self.bounds, len(self.point_ranges)
        buckets = min(k, -(-self.n // self.points_per_bucket)) or 1
        merged = np.zeros(0, np.int64)
        if self.merge:  # the repeated points first: the triangles are read through their merge
            merged, _ = self.merge_points(buckets)
            buckets = 0
        src = self.src
        asks = tasks.map(_requests, [(src, s, e, bounds) for s, e in self.triangle_ranges])
        heads = self.client.gather([tasks.part(a, 0) for a in asks])
        collapsed = _sorted_ids([r for _, r in heads])
        if len(collapsed):
            self.stop(validity.repeated_index_finding(collapsed))
        ask_sizes = [size for size, _ in heads]
        by_range = tasks.route(asks, ask_sizes, 1)  # per point range, the asks of the partitions using it
        joined = tasks.map(_answer, [(src, s, e, buckets, *by_range[j]) for j, (s, e) in enumerate(self.point_ranges)])
        del asks, by_range
        # Partition i's answers: from each point range it asked, at the rank of its ask there.
        askers = [np.flatnonzero([size[j] for size in ask_sizes]) for j in range(k)]
        answers = [
            [
                tasks.part(joined[j], 1 + buckets + int(np.searchsorted(askers[j], i)))
                for j in range(k)
                if ask_sizes[i][j]
            ]
            for i in range(len(self.triangle_ranges))
        ]
        repeated = [
            self.client.submit(_repeated_points, *(tasks.part(j, 1 + b) for j in joined), pure=False)
            for b in range(buckets)
        ]
        results = _wait(self.client, repeated + [tasks.part(j, 0) for j in joined], self.progress, "points")
        del joined, repeated
        groups = [g for part in results[:buckets] for g in part]
        unused = _sorted_ids(results[buckets:])
        duplicates = np.zeros((0, 2), np.int64)
        if self.merge:  # merged ids are no points of their own
            return _Points(unused[~_member(unused, merged)], duplicates, answers, merged)
        if groups:
            pinched: list[np.ndarray] = []
            rows: list[list[int]] = []
            for g in groups:
                used_members = g[~_member(g, unused)]
                if len(used_members) > 1:
                    pinched.append(used_members)
                stand_in = used_members[0] if len(used_members) else g[0]
                rows.extend([c, stand_in] for c in g if c != stand_in)
            if pinched:
                self.stop(validity.pinched_finding(_sorted_ids(pinched)))
            duplicates = np.array(sorted(rows), dtype=np.int64).reshape(-1, 2)
            self.report.findings.append(validity.copies_finding(duplicates))
            unused = unused[~_member(unused, np.unique(duplicates[:, 0]))]
        return _Points(unused, duplicates, answers, duplicates[:, 0])

    def quality(self, points: _Points, gates: dict):
        """The angles and the quality gates, from the triangles and the join's answers, as in memory."""
        from ..quality import combine

        parts = self.run(
            _quality_part,
            [
                (self.raw_src, self.src, s, e, gates, *points.answers[i])
                for i, (s, e) in enumerate(self.triangle_ranges)
            ],
            "quality",
        )
        points.answers.clear()
        return combine(parts)

    def merge_points(self, buckets: int) -> tuple[np.ndarray, np.ndarray]:
        """``merge_duplicates``: find the repeated points, record the merge, read the mesh through it from now on.

        Returns the merged ids (sorted) and the lowest id of each one's coordinates.
        """
        tasks = self.tasks
        by_bits = tasks.map(_bits_of_range, [(self.src, s, e, buckets) for s, e in self.point_ranges])
        repeated = [
            self.client.submit(_repeated_points, *(tasks.part(b, j) for b in by_bits), pure=False)
            for j in range(buckets)
        ]
        groups = [g for part in _wait(self.client, repeated, self.progress, "repeated points") for g in part]
        del by_bits, repeated
        merged = np.concatenate([g[1:] for g in groups] + [np.zeros(0, np.int64)])
        representative = np.concatenate([np.full(len(g) - 1, g[0]) for g in groups] + [np.zeros(0, np.int64)])
        order = np.argsort(merged)
        merged, representative = merged[order], representative[order]
        if len(merged):
            self.report.findings.append(validity.merged_finding(merged))
            (self.src,) = self.client.scatter([_Merged(self.source, merged, representative)], broadcast=True)
        return merged, representative

    def edges(self, points: _Points) -> tuple[np.ndarray, list[_EdgeResult], list[_EdgeResult]]:
        """Pass 3: orientation, pairing and the exact edge test; the clockwise triangles and what each part found."""
        tasks, src, n, bounds = self.tasks, self.src, self.n, self.edge_bounds
        conforming = self.report.mode == "conforming"
        ship_all = bool(self.line_ranges)  # every paired edge to its bucket, where the constraint keys are
        if n >= 3_000_000_000:
            raise UsageError("the distributed verify takes fewer than 3e9 points (edge keys are int64)")
        emitted = tasks.map(
            _local_edges,
            [(src, s, e, bounds, ship_all, *points.answers[i]) for i, (s, e) in enumerate(self.triangle_ranges)],
        )
        keys = tasks.map(_constraint_keys, [(src, s, e, bounds, points.duplicates) for s, e in self.line_ranges])
        heads = _wait(
            self.client,
            [self.client.submit(_head, e, pure=False) for e in emitted] + [tasks.part(c, 0) for c in keys],
            self.progress,
            "edges",
        )
        if not self.keep_answers:
            points.answers.clear()  # the workers may drop the join's answers
        orientations, local = [h[0] for h in heads[: len(emitted)]], [h[1] for h in heads[: len(emitted)]]
        pieces = tasks.route(emitted, [h[2] for h in heads[: len(emitted)]], 3)
        constraint_pieces = tasks.route(keys, heads[len(emitted) :], 1)
        del emitted, keys
        across = _wait(
            self.client,
            [
                self.client.submit(
                    _pair_across,
                    n,
                    pieces[j],
                    constraint_pieces[j] if constraint_pieces else [],
                    conforming,
                    pure=False,
                )
                for j in range(len(bounds) - 1)
                if pieces[j] or (constraint_pieces and constraint_pieces[j])
            ],
            self.progress,
            "pairs",
        )
        del pieces, constraint_pieces
        zero = _sorted_ids([z for z, _ in orientations])
        if len(zero):
            self.stop(validity.zero_area_finding(zero))
        clockwise = _sorted_ids([c for _, c in orientations])
        if len(clockwise):
            self.report.findings.append(validity.reoriented_finding(clockwise))
        non_manifold = np.unique(np.concatenate([r.non_manifold for r in local + across]))
        folded = np.setdiff1d(np.concatenate([r.folded for r in local + across]), non_manifold)
        if len(non_manifold) or len(folded):
            found = self.run(
                _triangles_with_edges,
                [(src, s, e, n, non_manifold, folded) for s, e in self.triangle_ranges],
                "errors",
                progress=False,
            )
            for keys_, i, build in (
                (non_manifold, 0, validity.non_manifold_finding),
                (folded, 1, validity.folded_finding),
            ):
                if len(keys_):
                    pairs = np.stack([keys_ // n, keys_ % n], axis=1)
                    self.report.findings.append(build(pairs, _sorted_ids([f[i] for f in found])))
            self.stop()
        return clockwise, local, across

    def boundary(self, points: _Points, clockwise: np.ndarray, across: list[_EdgeResult]) -> bool:
        """Pass 4, on the client: the boundary loops (overlaps end the check); whether they are the hull."""
        ids = np.zeros(0, np.int64)
        boundaries = [r.boundary for r in across] or [(ids, ids, ids, np.zeros((0, 2)))]
        he, start, end, p_start = (np.concatenate([b[i] for b in boundaries]) for i in range(4))
        order = np.argsort(he)
        he, start, end, p_start = he[order], start[order], end[order], p_start.reshape(-1, 2)[order]
        successor = _boundary_successor(self, he, start, end, clockwise)
        vertex_ids, local = np.unique(start, return_inverse=True)
        local_points = np.empty((len(vertex_ids), 2))
        local_points[local] = p_start
        seg = np.stack([local, np.searchsorted(vertex_ids, end)], axis=1)
        copies = points.stand_for_others

        def hull_on_loop(loop_vertices: np.ndarray) -> bool:
            parts = self.tasks.map(_hull_part, [(self.src, s, e, copies) for s, e in self.point_ranges])
            while len(parts) > 1:  # a tree reduction, 8 hulls at a time
                parts = self.tasks.map(_hull_merge, [tuple(parts[i : i + 8]) for i in range(0, len(parts), 8)])
            ((hull_ids, _),) = _wait(self.client, parts, self.progress, "hull")
            return bool(_member(hull_ids, np.unique(loop_vertices)).all())

        overlap, is_hull = validity.check_boundary_loops(
            local_points, seg, successor, he // 3, hull_on_loop, all_used=not len(points.unused), ids=vertex_ids
        )
        if overlap is not None:
            self.stop(overlap)
        return is_hull

    def conclude(self, points: _Points, is_hull: bool, local: list[_EdgeResult], across: list[_EdgeResult]) -> None:
        """The coverage, the counts and the non-Delaunay edges, as :func:`delcheck.check.verify` records them."""
        report, n = self.report, self.n
        if self.constraint_error is not None:
            self.stop()
        coverage = validity.Validation(
            mesh=None, unused_points=points.unused, boundary_is_convex_hull=is_hull, duplicates=points.duplicates
        )
        record_coverage(report, coverage)
        report.interior_edges = sum(r.interior for r in local + across)
        report.cocircular_edges = sum(r.cocircular for r in local + across)
        lo, hi, c, d, excess = (np.concatenate([r.failing[i] for r in local + across]) for i in range(5))
        location = np.concatenate([r.failing[5] for r in local + across]).reshape(-1, 2)
        kept = ~_member(_edge_keys(lo, hi, n), np.unique(np.concatenate([r.exempt for r in across] + [lo[:0]])))
        if self.line_ranges:
            report.constrained_edges = sum(r.constrained for r in across)
            missing = np.sort(np.concatenate([r.missing for r in across] + [lo[:0]]))
            if len(missing):
                record_missing_constraints(report, missing, n)
        if report.tolerance_deg is not None:
            tolerated = kept & (excess <= report.tolerance_deg)
            report.tolerated_edges = int(np.count_nonzero(tolerated))
            kept &= ~tolerated
        lo, hi, c, d, excess, location = lo[kept], hi[kept], c[kept], d[kept], excess[kept], location[kept]
        order = np.lexsort((hi, lo))
        report.non_delaunay_edges = [
            {"edge": [i, j], "opposite": [k, l], "angle_excess_deg": float(x), "location": loc}
            for i, j, k, l, x, loc in zip(
                lo[order].tolist(),
                hi[order].tolist(),
                c[order].tolist(),
                d[order].tolist(),
                excess[order].tolist(),
                location[order].tolist(),
            )
        ]
        kinds = "non-Delaunay edges"
        if report.mode == "conforming":
            ids, no_angle = lo[:0], np.zeros(0)
            parts = [r.non_gabriel for r in across] + [(ids, ids, ids, no_angle)]
            a, b, c, angle = (np.concatenate([p[i] for p in parts]) for i in range(4))
            rows, tolerated_boundary = non_gabriel_rows(a, b, c, angle, report.tolerance_deg)
            kinds = record_non_gabriel(report, rows, sum(len(r.boundary[0]) for r in across), tolerated_boundary)
        conclude(report, report.mode, report.tolerance_deg, kinds)


def verify(
    path,
    client,
    *,
    mode: str = "delaunay",
    merge_duplicates: bool = False,
    tolerance_deg: float | None = None,
    quality: dict | None = None,
    storage_options: dict | None = None,
    points_per_partition: int = POINTS_PER_PARTITION,
    triangles_per_partition: int = TRIANGLES_PER_PARTITION,
    lines_per_partition: int = LINES_PER_PARTITION,
    points_per_bucket: int = POINTS_PER_BITS_BUCKET,
    progress: Progress | None = None,
) -> Report:
    """Check exactly whether a mesh file is a Delaunay triangulation, on a Dask cluster.

    The workers read the file by ranges; the client reads only its header and
    small results (findings, the boundary, the non-Delaunay edges). The report
    equals :func:`delcheck.check.verify`'s on the same mesh, field for field
    (but ``seconds``).

    Parameters
    ----------
    path : str or os.PathLike
        A binary PLY whose faces are all triangles, or a directory holding
        ``points.npy`` ((n, 2) or (n, 3)), ``triangles.npy`` ((m, 3)) and
        optionally ``lines.npy`` ((k, 2) constraint segments): a local path
        every worker can open (a shared file system), or an fsspec URL
        (``s3://bucket/terrain.ply``, ``gs://``, ``file://``, ...).
    client : distributed.Client
        The cluster to run on.
    mode : {"delaunay", "constrained", "conforming"}
        As for :func:`delcheck.check.verify`; the lines are those of
        ``lines.npy``.
    merge_duplicates : bool
        As for :func:`delcheck.check.verify`: weld vertices with identical coordinates first.
    tolerance_deg : float, optional
        As for :func:`delcheck.check.verify`.
    quality : dict, optional
        As for :func:`delcheck.files.verify_file`: the gates of
        :func:`delcheck.quality.assess` (possibly none); a valid mesh's report
        then has its ``quality``.
    storage_options : dict, optional
        Options of a URL's file system (credentials, ``endpoint_url``, ...),
        as for ``fsspec.open``.
    points_per_partition, triangles_per_partition, lines_per_partition : int
        Rows each task reads.
    points_per_bucket : int
        About how many points each bucket of the repeated-points shuffle sorts.
    progress : callable, optional
        ``progress(pass_name, done, total)`` as partitions complete.

    Returns
    -------
    Report

    Raises
    ------
    delcheck.errors.ReadError
        A file that cannot be read.
    delcheck.errors.UsageError
        An input not read by ranges (another format, an ASCII PLY, a PLY face
        that is not a triangle), a URL of a file system not installed, or an
        unsupported mode.

    Examples
    --------
    >>> from distributed import Client  # doctest: +SKIP
    >>> with Client(n_workers=2) as client:  # doctest: +SKIP
    ...     report = verify("s3://lidar/terrain.ply", client)
    """
    if mode not in MODES:
        raise UsageError(f"mode must be one of {MODES}, not {mode!r}")
    if tolerance_deg is not None and not (np.isfinite(tolerance_deg) and tolerance_deg >= 0):
        raise UsageError("tolerance_deg must be a finite number >= 0")
    started = time.perf_counter()
    source = open_source(path, storage_options)
    report = Report(
        file=str(path), points=source.n_points, triangles=source.n_triangles, mode=mode, tolerance_deg=tolerance_deg
    )
    sizes = (
        max(1, int(points_per_partition)),
        max(1, int(triangles_per_partition)),
        max(1, int(lines_per_partition)),
        max(1, int(points_per_bucket)),
    )
    run = _Verify(client, source, report, progress, sizes, bool(merge_duplicates))
    run.keep_answers = quality is not None
    try:
        run.scan()
        points = run.points()
        clockwise, local, across = run.edges(points)
        is_hull = run.boundary(points, clockwise, across)
        run.conclude(points, is_hull, local, across)
        if quality is not None:
            report.quality = run.quality(points, quality)
    except _Invalid:
        report.valid = False
    except _cluster_failures() as e:
        raise ClusterError(
            f"the Dask cluster did not finish ({type(e).__name__}: {e}); a worker over its memory limit is "
            "restarted and loses what it held: more workers or a larger memory limit"
        ) from None
    report.seconds = time.perf_counter() - started
    return report


def _boundary_successor(run: _Verify, he, start, end, clockwise) -> np.ndarray:
    """For each boundary half-edge, the row of the boundary half-edge after it (as validity's rotation).

    Where one boundary half-edge leaves a vertex it is the successor; at a
    vertex several leave (a pinch), the triangles around it are fetched and
    the rotation of :func:`delcheck.validity._boundary_successor` is followed.
    """
    order = np.argsort(start, kind="stable")
    first = np.searchsorted(start[order], end)
    counts = np.searchsorted(start[order], end, side="right") - first  # boundary half-edges leaving each end
    successor = order[np.minimum(first, len(order) - 1)]
    pinch = np.unique(end[counts > 1])
    if not len(pinch):
        return successor
    found = run.run(_triangles_at, [(run.src, s, e, pinch, clockwise) for s, e in run.triangle_ranges], "pinch", False)
    ids = np.concatenate([f[0] for f in found])
    tris = np.concatenate([f[1] for f in found]).reshape(-1, 3)
    twin = {}
    for t, (x, y, z) in zip(ids.tolist(), tris.tolist()):
        for k, (u, v) in enumerate(((x, y), (y, z), (z, x))):
            twin[(v, u)] = 3 * t + k
    vertex_of = dict(zip(ids.tolist(), tris.tolist()))
    row_of = {int(h): r for r, h in enumerate(he.tolist())}
    for r in np.flatnonzero(_member(end, pinch)).tolist():
        f = int(next_halfedge(int(he[r])))
        while True:
            t, k = divmod(f, 3)
            u, v = vertex_of[t][k], vertex_of[t][(k + 1) % 3]
            g = twin.get((u, v))
            if g is None:
                break
            f = int(next_halfedge(g))
        successor[r] = row_of[f]
    return successor
