"""``verify`` on a Dask cluster: the same report as :func:`delcheck.check.verify`, from partitions.

The client reads the file's header (:func:`~delcheck.distributed.readers.open_source`)
and submits tasks (futures) of the worker functions of
:mod:`delcheck.distributed.partitions`; workers read row ranges, pass pieces
to each other, and return small results.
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
from ..check import (
    MODES,
    conclude,
    invalid_constraints_finding,
    non_gabriel_rows,
    record_coverage,
    record_missing_constraints,
    record_non_gabriel,
)
from ..errors import ClusterError, UsageError
from ..findings import ERROR, INFO, Finding
from ..mesh import next_halfedge
from ..report import Report
from .partitions import (
    _answer,
    _bits_of_range,
    _constraint_keys,
    _edge_keys,
    _EdgeResult,
    _head,
    _hull_merge,
    _hull_part,
    _local_edges,
    _member,
    _Merged,
    _pair_across,
    _quality_part,
    _repeated_points,
    _requests,
    _scan_lines,
    _scan_points,
    _scan_triangles,
    _triangles_at,
    _triangles_with_edges,
)
from .readers import MeshSource, open_source

__all__ = ["verify", "POINTS_PER_PARTITION", "TRIANGLES_PER_PARTITION", "LINES_PER_PARTITION", "POINTS_PER_BITS_BUCKET"]

POINTS_PER_PARTITION = 2_000_000
# Repeated points are found in buckets of about this many points: few enough buckets that the
# all-to-all shuffle on exact bits stays few tasks (ranges x buckets pieces), small enough
# for one worker to sort.
POINTS_PER_BITS_BUCKET = 8_000_000
# An edge goes to the bucket of its lower vertex id, in ranges of this many ids (about 6 half-edges each).
POINTS_PER_EDGE_BUCKET = 250_000
TRIANGLES_PER_PARTITION = 1_000_000
LINES_PER_PARTITION = 4_000_000

Progress = Callable[[str, int, int], None]


def _ranges(total: int, size: int) -> list[tuple[int, int]]:
    return [(s, min(s + size, total)) for s in range(0, total, size)] or [(0, 0)]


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
    """What the points pass found: the unused points, the copies, and the join's answers (kept on the workers)."""

    unused: np.ndarray
    duplicates: np.ndarray  # (copy, stand-in) rows, by copy
    answers: list  # per triangle range: the join's answers (futures) from the point ranges it uses, in order
    stand_for_others: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int64))  # copies or merged ids


class _Verify:
    """One distributed verify: the source, its partitions, the report, and the passes that fill it."""

    def __init__(
        self,
        client,
        source: MeshSource,
        report: Report,
        progress,
        sizes: tuple[int, int, int, int],
        merge: bool,
        keep_answers: bool,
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
        self.keep_answers = keep_answers  # for the quality pass, after the edge pass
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
        asks = tasks.map(_requests, [(src, s, e, bounds, self.merge) for s, e in self.triangle_ranges])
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
                (self.raw_src, None if self.src is self.raw_src else self.src, s, e, gates, *points.answers[i])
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
    delcheck.errors.ClusterError
        A cluster that could not finish (a worker killed, a result lost).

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
    run = _Verify(client, source, report, progress, sizes, bool(merge_duplicates), keep_answers=quality is not None)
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
