"""``verify`` on a Dask cluster: the same report as :func:`delcheck.check.verify`, from partitions.

The client reads the file's header (:func:`~delcheck.distributed.readers.open_source`)
and builds task graphs; workers read row ranges and return small results.
The passes mirror :func:`delcheck.validity.validate`, which stops at the first
kind of error, so each pass runs only when the ones before it found none:

1. scan: non-finite coordinates, the z range (planar or height field), vertex
   ids out of range, triangles repeating a vertex;
2. points: a shuffle on the exact coordinate bits finds repeated points; a
   shuffle of the vertex ids triangles use, by point range, finds the unused
   ones;
3. edges: each triangle partition gathers its coordinates by vertex id,
   orients its triangles exactly, pairs the edges it holds twice and tests
   them with the exact in-circle predicate (most edges: partitions of a mesh
   file are mostly contiguous patches); the other half-edges, and the keys
   and counts of the edges paired, are shuffled by undirected edge (1:
   boundary, 2 in opposite directions: an interior edge, tested there; 2 in
   the same direction: a fold; more, with the partitions' counts:
   non-manifold);
4. the boundary half-edges (a small set for a terrain) come to the client,
   which runs :func:`delcheck.validity.check_boundary_loops` on them; the
   convex hull, when needed, is a tree reduction of per-partition hulls.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from .. import validity
from .._star import angle_excess_rows
from ..check import conclude, edge_midpoints, record_coverage
from ..engine import core
from ..errors import UsageError
from ..findings import ERROR, INFO, Finding
from ..mesh import duplicate_groups, next_halfedge, prev_halfedge
from ..predicates import incircle, incircle_batch, orient2d, orient2d_batch
from ..report import Report
from .readers import MeshSource, open_source

__all__ = ["verify", "POINTS_PER_PARTITION", "TRIANGLES_PER_PARTITION"]

POINTS_PER_PARTITION = 2_000_000
TRIANGLES_PER_PARTITION = 1_000_000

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
    order = np.argsort(bucket, kind="stable")
    cuts = np.searchsorted(bucket[order], np.arange(1, k))
    parts = [np.split(c[order], cuts) for c in columns]
    return tuple(tuple(p[j] for p in parts) for j in range(k))


def _points_by_bits(source: MeshSource, start: int, stop: int, k: int) -> tuple:
    xy, _ = source.points(start, stop)
    bits = (xy + 0.0).view(np.uint64)  # + 0.0: -0.0 is 0.0, as == says
    bucket = (_mix(bits[:, 0], bits[:, 1]) % np.uint64(k)).astype(np.int64)
    return _split(bucket, k, np.arange(start, stop, dtype=np.int64), xy)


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


def _used_by_range(source: MeshSource, start: int, stop: int, bounds: np.ndarray) -> tuple:
    used = _unique_ids(source.triangles(start, stop).reshape(-1))
    cuts = np.searchsorted(used, bounds[1:-1])
    return tuple(np.split(used, cuts))


def _unused(start: int, stop: int, *pieces) -> np.ndarray:
    used = np.zeros(stop - start, dtype=bool)
    for p in pieces:
        used[p - start] = True
    return start + np.flatnonzero(~used)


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
    failing: tuple = ()  # (lo, hi, c, d, excess, midpoint)
    boundary: tuple = ()  # (he, start, end, p_start)
    non_manifold: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int64))  # edge keys
    folded: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int64))


def _test_pairs(pa, pb, pc, pd, lo, hi, c, d) -> tuple[int, int, tuple]:
    """The exact in-circle test of interior edges ``lo``-``hi`` (half-edge ``a -> b`` with ``c``, twin with ``d``)."""
    sign = _incircle(pa, pb, pc, pd)
    f = np.flatnonzero(sign > 0)
    failing = (
        lo[f],
        hi[f],
        np.minimum(c[f], d[f]),
        np.maximum(c[f], d[f]),
        angle_excess_rows(pa[f], pb[f], pc[f], pd[f]),
        edge_midpoints(np.concatenate([pa[f], pb[f]]), np.arange(len(f)), len(f) + np.arange(len(f))),
    )
    return len(sign), int(np.count_nonzero(sign == 0)), failing


def _local_edges(source: MeshSource, start: int, stop: int, n: int, k: int) -> tuple:
    """Orient the triangles ``start:stop`` exactly, pair and test their edges found twice here, and emit the rest.

    Returns ``(zero, clockwise)``, an :class:`_EdgeResult` of the edges paired
    here, then one piece per bucket: the half-edges whose edge occurs once here
    (``he, a, b, c``), and the keys of the edges paired here with their count
    (so a bucket sees every edge's total count: more than 2 is non-manifold).
    """
    t = source.triangles(start, stop)
    ids, local_t = np.unique(t, return_inverse=True)
    points = source.rows(ids)
    fast = _compiled_check(points, local_t.reshape(-1, 3))
    if fast is not None:
        return _local_edges_compiled(start, n, k, t, ids, points, *fast)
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
    e1, e2 = order[first[size == 2]], order[first[size == 2] + 1]
    opposite = a[e1] == b[e2]
    i1, i2 = e1[opposite], e2[opposite]
    p = xy.reshape(-1, 2)
    interior, cocircular, failing = _test_pairs(p[i1], p[nxt[i1]], p[prv[i1]], p[prv[i2]], lo[i1], hi[i1], c[i1], c[i2])
    local = _EdgeResult(
        interior=interior,
        cocircular=cocircular,
        failing=failing,
        non_manifold=key[order[first[size > 2]]],
        folded=key[e1[~opposite]],
    )
    single = order[first[size == 1]]
    claimed = order[first[size > 1]]
    del xy, p
    bucket = (_mix(key[single]) % np.uint64(k)).astype(np.int64)
    singles = _split(bucket, k, 3 * start + single, a[single], b[single], c[single])
    bucket = (_mix(key[claimed]) % np.uint64(k)).astype(np.int64)
    claims = _split(bucket, k, key[claimed], np.minimum(size[size > 1], 3).astype(np.uint8))  # 3: "more than 2"
    return (zero, start + cw), local, *zip(singles, claims)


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


def _local_edges_compiled(start, n, k, t, ids, points, halfedges, signs) -> tuple:
    """:func:`_local_edges` when the compiled pass paired the partition: every triangle counter-clockwise."""
    from .._fastcheck import UNDECIDED

    local_t = np.searchsorted(ids, t)  # ids is sorted: local vertex ids
    flat, local_flat = t.reshape(-1), local_t.reshape(-1)
    e = np.flatnonzero(halfedges > np.arange(len(halfedges)))  # each pair once, from its lower half-edge
    twin = halfedges[e]
    sign = signs[e]
    undecided = np.flatnonzero(sign == UNDECIDED)
    la, lb, lc, ld = (
        local_flat[e],
        local_flat[next_halfedge(e)],
        local_flat[prev_halfedge(e)],
        local_flat[prev_halfedge(twin)],
    )
    if len(undecided):
        u = undecided
        sign[u] = _incircle(points[la[u]], points[lb[u]], points[lc[u]], points[ld[u]])
    a, b = flat[e], flat[next_halfedge(e)]
    lo, hi = np.minimum(a, b), np.maximum(a, b)
    f = np.flatnonzero(sign > 0)
    _, _, failing = _test_pairs(
        points[la[f]], points[lb[f]], points[lc[f]], points[ld[f]], lo[f], hi[f], ids[lc[f]], ids[ld[f]]
    )
    local = _EdgeResult(interior=len(e), cocircular=int(np.count_nonzero(sign == 0)), failing=failing)
    single = np.flatnonzero(halfedges < 0)
    sa, sb, sc = flat[single], flat[next_halfedge(single)], flat[prev_halfedge(single)]
    key = _edge_keys(np.minimum(sa, sb), np.maximum(sa, sb), n)
    bucket = (_mix(key) % np.uint64(k)).astype(np.int64)
    singles = _split(bucket, k, 3 * start + single, sa, sb, sc)
    key = _edge_keys(lo, hi, n)
    bucket = (_mix(key) % np.uint64(k)).astype(np.int64)
    claims = _split(bucket, k, key, np.full(len(key), 2, dtype=np.uint8))
    none = np.zeros(0, dtype=np.int64)
    return (none, none), local, *zip(singles, claims)


def _pair_across(source: MeshSource, *pieces) -> _EdgeResult:
    """One bucket: pair the half-edges no partition paired alone, count every edge, test the new pairs exactly."""
    n = source.n_points
    he, a, b, c = (np.concatenate([p[0][i] for p in pieces]) for i in range(4))
    claimed = np.concatenate([p[1][0] for p in pieces])
    claimed_count = np.concatenate([p[1][1] for p in pieces])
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
    q = len(i1)
    xy = source.gather(np.concatenate([a[i1], b[i1], c[i1], c[i2], a[one]]))
    pa, pb, pc, pd, p_one = xy[:q], xy[q : 2 * q], xy[2 * q : 3 * q], xy[3 * q : 4 * q], xy[4 * q :]
    interior, cocircular, failing = _test_pairs(pa, pb, pc, pd, lo[i1], hi[i1], c[i1], c[i2])
    return _EdgeResult(
        interior=interior,
        cocircular=cocircular,
        failing=failing,
        boundary=(he[one], a[one], b[one], p_one),
        non_manifold=non_manifold,
        folded=key[e1[~opposite]],
    )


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


def _run(client, tasks: list, progress: Progress | None, label: str) -> list:
    """Compute delayed ``tasks`` on the cluster, reporting each completed one."""
    from distributed import as_completed

    futures = client.compute(tasks)
    if progress is not None:
        progress(label, 0, len(futures))
        for done, _ in enumerate(as_completed(futures), 1):
            progress(label, done, len(futures))
    results = client.gather(futures)
    del futures
    return results


def _sorted_ids(parts) -> np.ndarray:
    return np.sort(np.concatenate([np.asarray(p, dtype=np.int64) for p in parts])) if parts else np.zeros(0, np.int64)


def verify(
    path,
    client,
    *,
    mode: str = "delaunay",
    tolerance_deg: float | None = None,
    points_per_partition: int = POINTS_PER_PARTITION,
    triangles_per_partition: int = TRIANGLES_PER_PARTITION,
    progress: Progress | None = None,
) -> Report:
    """Check exactly whether a mesh file is a Delaunay triangulation, on a Dask cluster.

    The workers read the file by ranges; the client reads only its header and
    small results (findings, the boundary, the non-Delaunay edges). The report
    equals :func:`delcheck.files.verify_file`'s on the same file, field for field
    (but ``seconds``).

    Parameters
    ----------
    path : str or os.PathLike
        A binary PLY whose faces are all triangles, or a directory holding
        ``points.npy`` ((n, 2) or (n, 3)) and ``triangles.npy`` ((m, 3)). Every
        worker must be able to open it at this path (a shared file system).
    client : distributed.Client
        The cluster to run on.
    mode : {"delaunay", "constrained"}
        As for :func:`delcheck.check.verify`; these inputs have no constraint
        lines, so ``"constrained"`` fixes the boundary edges only.
    tolerance_deg : float, optional
        As for :func:`delcheck.check.verify`.
    points_per_partition, triangles_per_partition : int
        Rows each task reads.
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
        that is not a triangle, constraint lines), or an unsupported mode.

    Examples
    --------
    >>> from distributed import Client  # doctest: +SKIP
    >>> with Client(n_workers=2) as client:  # doctest: +SKIP
    ...     report = verify("terrain.ply", client)
    """
    from dask import delayed

    if mode not in ("delaunay", "constrained"):
        raise UsageError(f"mode {mode!r} is not checked by the distributed verify (delaunay, constrained)")
    if tolerance_deg is not None and not (np.isfinite(tolerance_deg) and tolerance_deg >= 0):
        raise ValueError("tolerance_deg must be a finite number >= 0")
    started = time.perf_counter()
    source = open_source(path)
    n, m = source.n_points, source.n_triangles
    point_ranges = _ranges(n, max(1, int(points_per_partition)))
    triangle_ranges = _ranges(m, max(1, int(triangles_per_partition)))
    src = delayed(source, pure=True)

    # Pass 1: the scan.
    scans = _run(
        client,
        [delayed(_scan_points)(src, s, e) for s, e in point_ranges]
        + [delayed(_scan_triangles)(src, s, e, n) for s, e in triangle_ranges],
        progress,
        "scan",
    )
    point_scans, triangle_scans = scans[: len(point_ranges)], scans[len(point_ranges) :]
    projection = "2d"
    if source.has_z:
        flat = [z for _, z in point_scans if z is not None]
        same = not flat or all(ok and z0 == flat[0][0] for z0, ok in flat)
        projection = "planar" if same else "height_field"
    report = Report(
        file=str(path), points=n, triangles=m, mode=mode, projection=projection, tolerance_deg=tolerance_deg
    )
    if projection == "height_field":
        report.findings.append(
            Finding.make("height_field", INFO, "3D height field (terrain): checked in its xy projection")
        )
    findings = report.findings

    def invalid() -> Report:
        report.valid = False
        report.seconds = time.perf_counter() - started
        return report

    bad = _sorted_ids([b for b, _ in point_scans])
    if len(bad):
        findings.append(validity.nonfinite_finding(bad))
    if m == 0:
        findings.append(validity.no_triangles_finding())
        return invalid()
    out = _sorted_ids([o for o, _ in triangle_scans])
    if len(out):
        findings.append(validity.out_of_range_finding(out, n))
    if any(f.severity == ERROR for f in findings):
        return invalid()
    repeated = _sorted_ids([r for _, r in triangle_scans])
    if len(repeated):
        findings.append(validity.repeated_index_finding(repeated))
        return invalid()

    # Pass 2: repeated points and unused points.
    k_points = len(point_ranges)
    by_bits = [delayed(_points_by_bits, nout=k_points)(src, s, e, k_points) for s, e in point_ranges]
    bounds = np.array([s for s, _ in point_ranges] + [n], dtype=np.int64)
    by_range = [delayed(_used_by_range, nout=k_points)(src, s, e, bounds) for s, e in triangle_ranges]
    results = _run(
        client,
        [delayed(_repeated_points)(*(b[j] for b in by_bits)) for j in range(k_points)]
        + [delayed(_unused)(s, e, *(u[j] for u in by_range)) for j, (s, e) in enumerate(point_ranges)],
        progress,
        "points",
    )
    groups = [g for part in results[:k_points] for g in part]
    unused = _sorted_ids(results[k_points:])
    copies, duplicates = np.zeros(0, np.int64), np.zeros((0, 2), np.int64)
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
            findings.append(validity.pinched_finding(_sorted_ids(pinched)))
            return invalid()
        duplicates = np.array(sorted(rows), dtype=np.int64).reshape(-1, 2)
        copies = duplicates[:, 0]
        findings.append(validity.copies_finding(duplicates))
        unused = unused[~_member(unused, np.unique(copies))]

    # Pass 3: orientation, pairing and the edge test.
    if n >= 3_000_000_000:
        raise UsageError("the distributed verify takes fewer than 3e9 points (edge keys are int64)")
    k_edges = len(triangle_ranges)
    emitted = [delayed(_local_edges, nout=k_edges + 2)(src, s, e, n, k_edges) for s, e in triangle_ranges]
    results = _run(
        client,
        [h[0] for h in emitted]
        + [h[1] for h in emitted]
        + [delayed(_pair_across)(src, *(h[j + 2] for h in emitted)) for j in range(k_edges)],
        progress,
        "edges",
    )
    orientations, edges = results[:k_edges], results[k_edges:]
    zero = _sorted_ids([z for z, _ in orientations])
    if len(zero):
        findings.append(validity.zero_area_finding(zero))
        return invalid()
    clockwise = _sorted_ids([c for _, c in orientations])
    if len(clockwise):
        findings.append(validity.reoriented_finding(clockwise))
    non_manifold = np.unique(np.concatenate([r.non_manifold for r in edges]))
    folded = np.setdiff1d(np.concatenate([r.folded for r in edges]), non_manifold)
    if len(non_manifold) or len(folded):
        found = _run(
            client,
            [delayed(_triangles_with_edges)(src, s, e, n, non_manifold, folded) for s, e in triangle_ranges],
            None,
            "errors",
        )
        for keys, i, build in ((non_manifold, 0, validity.non_manifold_finding), (folded, 1, validity.folded_finding)):
            if len(keys):
                pairs = np.stack([keys // n, keys % n], axis=1)
                findings.append(build(pairs, _sorted_ids([f[i] for f in found])))
        return invalid()

    # Pass 4: the boundary, on the client.
    across = edges[k_edges:]
    he, start, end, p_start = (np.concatenate([r.boundary[i] for r in across]) for i in range(4))
    order = np.argsort(he)
    he, start, end, p_start = he[order], start[order], end[order], p_start.reshape(-1, 2)[order]
    successor = _boundary_successor(client, src, triangle_ranges, he, start, end, clockwise)
    vertex_ids, local = np.unique(start, return_inverse=True)
    local_points = np.empty((len(vertex_ids), 2))
    local_points[local] = p_start
    seg = np.stack([local, np.searchsorted(vertex_ids, end)], axis=1)

    def hull_on_loop(loop_vertices: np.ndarray) -> bool:
        parts = [delayed(_hull_part)(src, s, e, copies) for s, e in point_ranges]
        while len(parts) > 1:  # a tree reduction, 8 hulls at a time
            parts = [delayed(_hull_merge)(*parts[i : i + 8]) for i in range(0, len(parts), 8)]
        ((hull_ids, _),) = _run(client, parts, progress, "hull")
        return bool(_member(hull_ids, np.unique(loop_vertices)).all())

    overlap, is_hull = validity.check_boundary_loops(
        local_points, seg, successor, he // 3, hull_on_loop, all_used=not len(unused), ids=vertex_ids
    )
    if overlap is not None:
        findings.append(overlap)
        return invalid()

    coverage = validity.Validation(
        mesh=None, unused_points=unused, boundary_is_convex_hull=is_hull, duplicates=duplicates
    )
    record_coverage(report, coverage)
    report.interior_edges = sum(r.interior for r in edges)
    report.cocircular_edges = sum(r.cocircular for r in edges)
    lo, hi, c, d, excess = (np.concatenate([r.failing[i] for r in edges]) for i in range(5))
    location = np.concatenate([r.failing[5] for r in edges]).reshape(-1, 2)
    if tolerance_deg is not None:
        tolerated = excess <= tolerance_deg
        report.tolerated_edges = int(np.count_nonzero(tolerated))
        kept = ~tolerated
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
    conclude(report, mode, tolerance_deg)
    report.seconds = time.perf_counter() - started
    return report


def _boundary_successor(client, src, triangle_ranges, he, start, end, clockwise) -> np.ndarray:
    """For each boundary half-edge, the row of the boundary half-edge after it (as validity's rotation).

    Where one boundary half-edge leaves a vertex it is the successor; at a
    vertex several leave (a pinch), the triangles around it are fetched and
    the rotation of :func:`delcheck.validity._boundary_successor` is followed.
    """
    from dask import delayed

    order = np.argsort(start, kind="stable")
    first = np.searchsorted(start[order], end)
    counts = np.searchsorted(start[order], end, side="right") - first  # boundary half-edges leaving each end
    successor = order[np.minimum(first, len(order) - 1)]
    pinch = np.unique(end[counts > 1])
    if not len(pinch):
        return successor
    found = _run(
        client, [delayed(_triangles_at)(src, s, e, pinch, clockwise) for s, e in triangle_ranges], None, "pinch"
    )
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
