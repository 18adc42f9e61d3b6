"""``repair``: check the arguments, validate, repair in place or rebuild, gather the statistics, self-check."""

from __future__ import annotations

import time
from collections.abc import Callable

import numpy as np

from .. import engine, validity
from ..errors import InvalidMeshError, UsageError
from ..findings import ERROR
from . import cpu, far
from .inplace import repair_in_place
from .rebuild import rebuild_from_points
from .result import MODES, FlipReference, InPlace, RebuildInstead, RepairResult, Stats
from .selfcheck import boundary_keys, self_check
from .stats import rebuilt_stats
from .work import Work


def repair(
    points: np.ndarray,
    triangles: np.ndarray | None = None,
    lines: np.ndarray | None = None,
    *,
    mode: str = "delaunay",
    rebuild: bool = False,
    merge_duplicates: bool = False,
) -> RepairResult:
    """Repair ``triangles`` into the Delaunay (or constrained Delaunay) triangulation.

    Parameters
    ----------
    points : array_like of float64, shape (n, 2)
        The point set; never modified, reordered or moved.
    triangles : array_like of int, shape (m, 3), optional
        The input triangulation (either orientation). None or empty: build
        the Delaunay triangulation of ``points``.
    lines : array_like of int, shape (k, 2), optional
        Constraint segments, kept in ``mode="constrained"`` (they must be edges
        of the input); ignored otherwise.
    mode : {"delaunay", "constrained"}
        ``"delaunay"``: the result is the Delaunay triangulation of all points
        (concavities and holes filled, unused points inserted).
        ``"constrained"``: boundary edges and ``lines`` are never flipped; the
        result is the constrained Delaunay triangulation of the input's own
        domain, with the unused points inside it inserted.
    rebuild : bool
        Ignore the connectivity and build from the points alone.
    merge_duplicates : bool
        Weld vertices with identical coordinates (lowest id kept) instead of
        raising when triangles use two of them. Without it an unused copy of
        a point is kept, unused, as every vertex is (the point set is a set;
        a rebuild triangulates one copy of each point, the lowest-numbered).

    Returns
    -------
    RepairResult

    Raises
    ------
    delcheck.errors.InvalidMeshError
        Invalid input without ``rebuild`` (the message of the first error
        finding), two used vertices with the same coordinates without
        ``merge_duplicates``, fewer than 3
        distinct points, all points collinear, a constraint that is not an
        edge of the input.
    delcheck.errors.UsageError
        Unknown mode, badly shaped arrays, or constraints that a rebuild
        cannot keep.
    delcheck.errors.InternalError
        The self-check found the result not (constrained) Delaunay.

    Examples
    --------
    >>> kite = np.array([[0.0, 0.0], [4.0, -1.0], [8.0, 0.0], [4.0, 1.0]])
    >>> r = repair(kite, np.array([[0, 1, 2], [0, 2, 3]]))
    >>> r.flips, sorted(map(sorted, r.triangles.tolist()))
    (1, [[0, 1, 3], [1, 2, 3]])
    """
    return repair_arrays(points, triangles, lines, mode=mode, rebuild=rebuild, merge_duplicates=merge_duplicates)


class _Laps:
    """Seconds per phase, added into ``timings``: each :meth:`lap` ends the phase begun at the previous one."""

    def __init__(self, timings: dict[str, float]):
        self.timings = timings
        self.last = time.perf_counter()

    def lap(self, name: str) -> None:
        now = time.perf_counter()
        self.timings[name] = self.timings.get(name, 0.0) + now - self.last
        self.last = now


def _used(triangles: np.ndarray, n: int) -> np.ndarray:
    used = np.zeros(n, dtype=bool)
    used[triangles.reshape(-1)] = True
    return used


def _take_in_place(result: RepairResult, outcome: InPlace, n_input: int, previously_unused: int) -> None:
    """Fill ``result`` from a repair in place (all but the statistics and the check)."""
    n = len(result.points)
    assert result.vertex_map is not None
    result.triangles = outcome.triangles
    result.lines = outcome.lines
    result.flips = outcome.flips
    result.exact_fallbacks = outcome.exact_fallbacks
    result.triangles_added = len(outcome.triangles) - n_input
    if outcome.all_used:
        result.unused_points = np.zeros(0, dtype=np.int64)
    else:
        result.unused_points = np.flatnonzero(~_used(outcome.triangles, n) & (result.vertex_map == np.arange(n)))
    # Input vertices are never dropped: the inserted ones are the unused ones now used.
    result.inserted_points = previously_unused - len(result.unused_points)


def _take_rebuilt(result: RepairResult, w: Work, tris_in: np.ndarray) -> Stats:
    """Fill ``result`` from a rebuild (all but the check); returns its statistics."""
    n = len(result.points)
    vertex_map = result.vertex_map
    assert vertex_map is not None
    keep = ~w.outside[: w.m]
    out = w.triangles() if keep.all() else w.T[: 3 * w.m].reshape(-1, 3)[keep]
    result.triangles = out
    result.lines = np.zeros((0, 2), dtype=np.int64)
    result.flips = w.flips
    result.exact_fallbacks = w.exact_fallbacks
    used = _used(out, n)
    result.unused_points = np.flatnonzero(~used & (vertex_map == np.arange(n)))
    result.triangles_added = len(out)
    valid_rows = ((tris_in >= 0) & (tris_in < n)).all(axis=1)
    used_in = _used(vertex_map[tris_in[valid_rows]], n)
    result.inserted_points = int(np.count_nonzero(used & ~used_in))
    return rebuilt_stats(w, out, tris_in, vertex_map, n)


def repair_arrays(
    points,
    triangles,
    lines,
    *,
    mode: str,
    rebuild: bool,
    merge_duplicates: bool,
    meanwhile: Callable[[RepairResult], None] | None = None,
) -> RepairResult:
    """:func:`repair`; ``meanwhile(result)``, when given, runs once the result is final.

    On a large result with a second core idle, ``meanwhile`` runs while the
    self-check does (in another thread); otherwise after it has passed. Either
    way this raises as usual when the check fails, once both are done, so
    ``meanwhile`` must leave nothing behind that the caller cannot undo
    (:func:`delcheck.repair_file` writes a temporary file).
    """
    started = time.perf_counter()
    if mode not in MODES:
        raise UsageError(f"mode must be one of {MODES}, not {mode!r}")
    points = np.asarray(points, dtype=np.float64)
    if points.ndim != 2 or points.shape[1] != 2:
        raise UsageError("points must have shape (n, 2)")
    n = len(points)
    tris_in = np.zeros((0, 3), dtype=np.int64) if triangles is None else np.asarray(triangles)
    if tris_in.size and (tris_in.ndim != 2 or tris_in.shape[1] != 3):
        raise UsageError("triangles must have shape (m, 3)")
    tris_in = tris_in.reshape(-1, 3).astype(np.int64, copy=False)  # never modified
    constrained = mode == "constrained"
    lines_in = (
        np.zeros((0, 2), dtype=np.int64)
        if (lines is None or not constrained)
        else np.asarray(lines, dtype=np.int64).reshape(-1, 2)
    )
    if len(lines_in):
        bad = ((lines_in < 0) | (lines_in >= n)).any(axis=1) | (lines_in[:, 0] == lines_in[:, 1])
        if bad.any():
            raise InvalidMeshError(f"{int(bad.sum())} line cells use vertex ids outside [0, {n}) or repeat one")

    result = RepairResult(
        points=points, triangles=np.zeros((0, 3), dtype=np.int64), lines=np.zeros((0, 2), dtype=np.int64), mode=mode
    )
    laps = _Laps(result.timings)
    expected_unused: np.ndarray | None = None
    flipped: FlipReference | None = None
    hull_keys = None  # the input's boundary half-edges, when they are its convex hull
    stats: Callable[[], Stats] | None = None  # when not computed yet
    w: Work | None = None  # a rebuild from the points

    if len(tris_in) == 0 or rebuild:
        w, result.vertex_map = rebuild_from_points(points, lines_in)
        result.rebuilt = True
        result.rebuild_reason = "rebuild requested" if len(tris_in) else "no triangles: built from the points"
    else:
        far_hint = (
            len(tris_in) >= engine.REPAIR_LARGE_TRIANGLES
            and mode == "delaunay"
            and not merge_duplicates
            and engine.fast_kernels(len(tris_in)) is not None
            and far.looks_far(points, tris_in)
        )
        second = cpu.second_core_idle()
        speculation = far.Speculation(points) if far_hint and second else None
        try:
            # A far input's in-circle signs are computed later, if at all (see repair_in_place).
            # The check's two threads only on a free core (not the speculation's): split over
            # one busy core, a step waits for its slower half.
            validation = validity.validate(
                points,
                tris_in,
                merge_duplicates=merge_duplicates,
                signs=not far_hint,
                parts=2 if second and speculation is None else 1,
            )
            laps.lap("validate")
            errors = [f for f in validation.findings if f.severity == ERROR]
            if errors or validation.mesh is None:
                first = errors[0] if errors else None
                raise InvalidMeshError(f"{first.code}: {first.message}" if first else "the input is not a valid mesh")
            result.findings = list(validation.findings)
            vertex_map = validation.vertex_map
            mesh = validation.mesh
            assert vertex_map is not None
            unmerged = not merge_duplicates or np.array_equal(vertex_map, np.arange(n))
            if mode == "delaunay" and validation.boundary_is_convex_hull and unmerged:
                # (taken before the flips, which may work in the mesh's own arrays)
                hull_keys = boundary_keys(mesh.triangles, mesh.halfedges, n)
            # The validated triangles are the input's unless vertices were merged or triangles reoriented.
            same = unmerged and not any(f.code == "reoriented_triangles" for f in validation.findings)
            outcome: InPlace | None = None
            try:
                outcome = repair_in_place(
                    points,
                    mesh,
                    validation,
                    lines_in,
                    vertex_map,
                    constrained,
                    speculation,
                    original=tris_in if same else None,
                    far_hint=far_hint,
                )
            except RebuildInstead as instead:
                result.rebuild_reason = instead.reason
        finally:
            if speculation is not None:
                speculation.stop()
        if outcome is None:
            w, vertex_map = rebuild_from_points(points, np.zeros((0, 2), dtype=np.int64), stand_in=vertex_map)
            result.rebuilt = True
        result.vertex_map = vertex_map

    laps.lap("repair")
    if w is not None:
        result.source_triangles, result.edges_changed = _take_rebuilt(result, w, tris_in)
    else:
        assert outcome is not None
        _take_in_place(result, outcome, len(tris_in), len(validation.unused_points))
        expected_unused = outcome.expected_unused
        stats = outcome.stats
        flipped = outcome.flipped
    laps.lap("stats")

    beside = len(result.triangles) >= engine.REPAIR_LARGE_TRIANGLES and cpu.second_core_idle()

    def check() -> None:
        # Its compiled pass in two threads when a core is free (the write beside it is short).
        parts = 2 if beside else 1
        self_check(result, merge_duplicates, expected_unused, hull_keys, parts=parts, flipped=flipped)

    if beside:
        # The check in a second thread (its kernels release the GIL); here, meanwhile,
        # the statistics and ``meanwhile`` (the write).
        checking = cpu.Background(check, "delcheck-check")
        try:
            if stats is not None:
                result.source_triangles, result.edges_changed = stats()
            laps.lap("stats")
            if meanwhile is not None:
                meanwhile(result)
                laps.lap("write")
        finally:
            checking.join()
        checking.result()  # raises the check's failure
        laps.lap("self_check")  # (waiting for it)
        result.timings["self_check"] = checking.seconds
    else:
        if stats is not None:
            result.source_triangles, result.edges_changed = stats()
        laps.lap("stats")
        check()
        laps.lap("self_check")
        if meanwhile is not None:
            meanwhile(result)
            laps.lap("write")
    result.seconds = time.perf_counter() - started
    return result
