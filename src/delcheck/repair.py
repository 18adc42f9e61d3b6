"""``repair``: turn a triangulation into the Delaunay (or constrained Delaunay) one.

The repair is *star-based* and minimal: it starts from the input and only
changes what the exact check says is wrong.

1. **Cover the convex hull** (default mode). Boundary "ears" are closed: two
   consecutive boundary half-edges ``a -> b -> c`` that turn right get the
   triangle ``(a, c, b)`` when no other boundary vertex lies in it. When no
   right turn is left, the outer loop is the convex hull and holes are closed.
2. **Lawson flips**, in a compiled loop (:func:`delcheck._repair_kernels.lawson`): every interior
   edge is tested with the exact in-circle kernel (on large meshes only the
   edges the validation's check found failing are queued: the others are
   locally Delaunay already); an edge is flipped only when ``incircle > 0``
   strictly, and the four outer edges of the flipped quadrilateral are pushed
   back onto the stack. Cocircular edges are never flipped, so there is no
   cycling, and no edge that is a Delaunay edge of the points (one with an
   empty circle) is ever flipped: every such input edge is kept, in every
   order of flips. Each flip strictly lowers the lifted-paraboloid volume, so
   the loop terminates.
3. **Insert unused points**: locate each by a walk with exact orientation
   tests, split its triangle (or the edge it lies on), or, outside the hull,
   join it to every hull edge it sees; then legalize with the same flip loop.

A large mesh that needs only flips but is far from Delaunay (most of its
triangles very obtuse and many edges failing, or more flips foreseen than
:data:`FAR_FLIPS_PER_VERTEX` per vertex) is instead rebuilt from its points by
incremental insertion (:func:`delcheck._repair_kernels.rebuild`), possibly in
a second thread while it is validated, and its triangles that are input
triangles go to their input slots. When the insertion met no four cocircular
points, the Delaunay triangulation is unique: the result is exactly what the
flips would reach. Otherwise every input edge that is a Delaunay edge (a chord
of a cocircular polygon) is brought in by flipping cocircular edges
(:func:`delcheck._repair_kernels.reconcile`), so that, as with the flips,
every input edge with an empty circle is kept.

With ``mode="constrained"`` boundary edges and ``lines`` are never flipped,
and the result is the constrained Delaunay triangulation of the input's own
domain. With no triangles, or ``rebuild=True``, the triangulation is built
from the points alone (incremental insertion).

Before returning, the result is re-verified exactly and independently of how
it was made (:func:`_self_check`: :func:`delcheck.check.verify`, or on large
meshes over the input's own hull the same tests without the parts that
cannot have changed); if it is not (constrained) Delaunay,
:class:`~delcheck.errors.InternalError` is raised: a wrong result is never
returned. :func:`repair_file` writes the output meanwhile, under a temporary
name, and renames it over the target only once the check has passed.

>>> import numpy as np
>>> kite = np.array([[0.0, 0.0], [4.0, -1.0], [8.0, 0.0], [4.0, 1.0]])
>>> r = repair(kite, np.array([[0, 1, 2], [0, 2, 3]]))
>>> r.flips, sorted(map(sorted, r.triangles.tolist()))
(1, [[0, 1, 3], [1, 2, 3]])
"""

from __future__ import annotations

import time
from collections import deque
from dataclasses import dataclass, field

import numpy as np

from .engine import core as engine_core
from .engine import engine
from .errors import InternalError, InvalidMeshError, UsageError
from .findings import ERROR
from .predicates import incircle, orient2d, orient2d_scalar

# The kernels (and their constants) that delcheck._core has: every one repair
# calls. On the compiled engine they come from there; on the numpy engine from
# delcheck._repair_kernels (numba), the same code statement for statement
# (tests/test_core_repair.py compares them array for array).
_COMPILED_KERNELS = frozenset(
    {
        "lawson",
        "lawson_region",
        "seed_deferred",
        "edge_flags",
        "flip_stats",
        "check_flipped",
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
        "insertion_order",
        "rebuild",
        "finish",
        "reconcile",
        "rebuild_stats",
        "input_edge_keys",
        "sorted_difference",
        "shared_candidates",
        "count_common",
        "BUILD_OK",
        "BUILD_UNDECIDED",
        "BUILD_COLLINEAR",
        "BUILD_STUCK",
        "BUILD_DUPLICATE",
        "BUILD_CANCELLED",
        "_push",
        "walk",
        "sweep",
        "stats_in_place",
    }
)


class _Kernels:
    """Repair's kernels: :mod:`delcheck._core`'s (see ``_COMPILED_KERNELS``) on the compiled engine,
    else :mod:`delcheck._repair_kernels`, imported at first use.

    The latter imports numba, which :func:`delcheck.engine.preload` may still be
    loading in the background (numpy engine only): meanwhile this module reads
    the file and runs the validation's numpy passes.
    """

    def __getattr__(self, name):
        if name in _COMPILED_KERNELS:
            core = engine_core()
            if core is not None:
                return getattr(core, name)
        try:
            from . import _repair_kernels
        except ImportError as exc:  # numba: an optional extra since the extension has every kernel
            raise UsageError(
                "repair needs the C extension delcheck._core (not built here, or DELCHECK_ENGINE=numpy) "
                f"or numba for its kernels: pip install 'delcheck[numba]' ({exc})"
            ) from None
        return getattr(_repair_kernels, name)  # (not cached: tests patch the module)


_rk = _Kernels()

__all__ = ["repair", "repair_file", "RepairResult", "MODES"]

MODES = ("delaunay", "constrained")


@dataclass
class RepairResult:
    """The outcome of :func:`repair`.

    Attributes
    ----------
    points : ndarray of float64, shape (n, 2)
        The input points, untouched and in their original order.
    triangles : ndarray of int64, shape (m', 3)
        The repaired triangulation, counter-clockwise. Input triangles keep
        their slots (flips rewrite a slot in place); new triangles follow.
    lines : ndarray of int64, shape (k, 2)
        Constraint segments of the result (``mode="constrained"``): the input's
        ``lines``, where an inserted point split one, as its two halves.
        Empty in the default mode.
    mode : str
    flips : int
        Edge flips performed. A large input far from Delaunay that was rebuilt
        into its own slots (see the module docstring) has few or none: only
        those tried before giving up; ``edges_changed`` says what changed.
    inserted_points : int
        Vertices the result uses that no input triangle used.
    triangles_added : int
        ``len(triangles) - len(input triangles)`` (triangles created by filling
        the hull and by point insertion); all output triangles when rebuilt.
    edges_changed : int
        Undirected edges of the result that are not edges of the input.
    seconds : float
    source_triangles : ndarray of int64, shape (m',)
        For each output triangle, the id of the input triangle with the same
        three vertices (carry its cell data), or -1 for a new triangle.
    rebuilt : bool
        The result was built from the points alone (no triangles, ``rebuild``,
        or the input could not be repaired in place).
    rebuild_reason : str or None
    unused_points : ndarray of int64
        Vertices the result does not use (merged duplicates excluded): in
        constrained mode, the unused points outside the domain.
    vertex_map : ndarray of int64, shape (n,)
        The vertex each input vertex stands for: itself, the lowest-numbered
        vertex with the same coordinates when duplicates were merged, or the
        copy the result uses for an unused copy of a point.
    findings : list of Finding
        Non-error findings of the input's validation (reoriented triangles,
        merged duplicates, ...).
    check : Report
        The self-check's report on the result (:func:`_self_check`).
    timings : dict
        Seconds per phase: ``validate``, ``repair`` (filling, flips,
        insertion, or the rebuild), ``stats``, ``self_check``, and ``write``
        from :func:`repair_file` (which may overlap the self-check).
    exact_fallbacks : int
        Steps the compiled kernels could not decide (coordinates spanning
        extreme exponent ranges) and that were decided in Python instead:
        in-circle tests, point walks, or the whole sweep.
    """

    points: np.ndarray
    triangles: np.ndarray
    lines: np.ndarray
    mode: str
    flips: int = 0
    inserted_points: int = 0
    triangles_added: int = 0
    edges_changed: int = 0
    seconds: float = 0.0
    source_triangles: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=np.int64))
    rebuilt: bool = False
    rebuild_reason: str | None = None
    unused_points: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=np.int64))
    vertex_map: np.ndarray | None = None
    findings: list = field(default_factory=list)
    check: object = None
    timings: dict = field(default_factory=dict)
    exact_fallbacks: int = 0

    @property
    def unchanged(self) -> np.ndarray:
        """Boolean mask of the output triangles that are input triangles."""
        return self.source_triangles >= 0

    def to_dict(self) -> dict:
        """The statistics as plain JSON-able values (no arrays)."""
        return {
            "mode": self.mode,
            "triangles": int(len(self.triangles)),
            "flips": self.flips,
            "inserted_points": self.inserted_points,
            "triangles_added": self.triangles_added,
            "edges_changed": self.edges_changed,
            "unchanged_triangles": int(np.count_nonzero(self.unchanged)),
            "unused_points": [int(v) for v in self.unused_points],
            "rebuilt": self.rebuilt,
            "rebuild_reason": self.rebuild_reason,
            "seconds": self.seconds,
            "engine": engine(),
        }


# ---------------------------------------------------------------------------
# The working triangulation


class _Work:
    """Flat, growable triangle / twin / fixed arrays of the mesh being repaired."""

    PENDING = 4096

    def __init__(
        self,
        points: np.ndarray,
        triangles: np.ndarray,
        halfedges: np.ndarray | None,
        capacity: int,
        adopt: bool = False,
    ):
        """``adopt``: use ``triangles`` and ``halfedges`` (int64, C-contiguous) as the
        working arrays themselves, without copying (they are modified); needs
        ``capacity <= len(triangles)``."""
        m = len(triangles)
        cap = max(capacity, m, 1)
        self.points = points
        self.px = np.ascontiguousarray(points[:, 0], dtype=np.float64)
        self.py = np.ascontiguousarray(points[:, 1], dtype=np.float64)
        self.xy = np.ascontiguousarray(points, dtype=np.float64)
        if (
            adopt
            and cap == m
            and triangles.dtype == np.int64
            and triangles.flags.c_contiguous
            and halfedges is not None
            and halfedges.dtype == np.int64
            and halfedges.flags.c_contiguous
        ):
            self.T = triangles.reshape(-1)
            self.H = halfedges
        else:
            # Only [: 3 * m] is ever read; np.empty / np.zeros avoid touching the rest.
            self.T = np.empty(3 * cap, dtype=np.int64)
            self.H = np.empty(3 * cap, dtype=np.int64)
            self.T[: 3 * m] = triangles.reshape(-1)
            if halfedges is not None:
                self.H[: 3 * m] = halfedges
        self.fixed = np.zeros(3 * cap, dtype=np.uint8)
        self.made = np.zeros(3 * cap, dtype=np.uint8)  # 1: made by a flip (see _rk._flip)
        self.outside = np.zeros(cap, dtype=bool)
        self.stack = np.empty(3 * cap, dtype=np.int64)
        self.instack = np.zeros(3 * cap, dtype=np.uint8)
        self.ctl = np.zeros(_rk.CTL_SIZE, dtype=np.int64)
        self.ctl[_rk.LIMIT] = -1
        self.m = m
        self.exact_fallbacks = 0
        self._xy_lists = None
        self.seed = 12345
        self.pend_e = np.empty(self.PENDING, dtype=np.int64)
        self.pend_quad = np.empty((self.PENDING, 4), dtype=np.int64)
        self.signs = np.zeros(1, dtype=np.int8)
        self.removed = np.zeros(1, dtype=np.int64)
        self.tracking = False
        self.edges = None  # the number of edges, when known without H
        self._resolved = (np.zeros(0, dtype=np.int64), np.zeros((0, 4), dtype=np.int64), np.zeros(0, dtype=np.int8))
        self._regions: bool | None = None  # see split_first_pass

    @property
    def sp(self) -> int:
        return int(self.ctl[_rk.SP])

    @sp.setter
    def sp(self, value: int) -> None:
        self.ctl[_rk.SP] = value

    @property
    def flips(self) -> int:
        return int(self.ctl[_rk.FLIPS])

    # -- storage ----------------------------------------------------------
    def reserve(self, extra: int) -> None:
        """Make room for ``extra`` more triangles."""
        need = self.m + extra
        cap = len(self.outside)
        if need <= cap:
            return
        new = max(need, cap + cap // 2 + 64)

        def grow(a, size, fill):
            b = np.full(size, fill, dtype=a.dtype)
            b[: len(a)] = a
            return b

        self.T = grow(self.T, 3 * new, -1)
        self.H = grow(self.H, 3 * new, -1)
        self.fixed = grow(self.fixed, 3 * new, 0)
        self.made = grow(self.made, 3 * new, 1)
        self.instack = grow(self.instack, 3 * new, 0)
        self.stack = grow(self.stack, 3 * new, 0)
        self.outside = grow(self.outside, new, False)

    def triangles(self) -> np.ndarray:
        return self.T[: 3 * self.m].reshape(-1, 3).copy()

    # -- the flip loop ----------------------------------------------------
    def push(self, e: int) -> None:
        self.sp = _rk._push(self.stack, self.sp, self.instack, self.H, self.fixed, e)

    def push_all(self) -> None:
        """Queue every interior, non-fixed edge once (ascending half-edge id), at the next :meth:`lawson`."""
        self.ctl[_rk.SEED] = _rk.SEED_ALL

    def push_failing(self, signs: np.ndarray) -> None:
        """Queue, at the next :meth:`lawson`, only the edges whose in-circle sign is 1 or undecided.

        ``signs``: the check's signs per smaller half-edge of the current
        triangles (:attr:`delcheck.validity.Validation.halfedge_signs`). The
        other edges are locally Delaunay already, which is all the loop
        needs to know about an edge that is not queued.
        """
        self.signs = np.ascontiguousarray(signs, dtype=np.int8)
        self.ctl[_rk.SEED] = _rk.SEED_SIGNS

    def start_tracking(self) -> None:
        """Record the input edges flips remove, for :func:`_rk.flip_stats` (after flips only).

        Every current edge must be an input edge (``made`` all 0: nothing but
        flips has changed the triangles).
        """
        self.removed = np.empty(2 * self.m + 16, dtype=np.int64)  # at most one entry per input edge
        self.ctl[_rk.TRACK] = 1
        self.tracking = True

    # Parts of the first pass of split_first_pass: a constant, so that the result never
    # depends on the threads there are.
    REGIONS = 2

    def split_first_pass(self, threaded: bool) -> None:
        """Start the next :meth:`lawson`, seeded by :meth:`push_failing`, with :data:`REGIONS` parts.

        Each part is :func:`delcheck._repair_kernels.lawson_region` on a range
        of triangle slots (in a thread of its own when ``threaded``): on
        meshes stored in spatial order, as meshers write them, nearly every
        flip is inside one part. What the parts leave is then queued for the
        usual loop. The result is the same with ``threaded`` or without.
        """
        self._regions = bool(threaded)

    def _first_pass_in_regions(self, limit: int) -> bool:
        """:meth:`split_first_pass`'s parts; False when one went over its share of ``limit``."""
        import threading

        threaded, self._regions = self._regions, None
        m, parts, ctl = self.m, self.REGIONS, self.ctl
        cuts = [m * k // parts for k in range(parts + 1)]
        deferred = np.empty(3 * m, dtype=np.int64)
        outs = [np.zeros(4, dtype=np.int64) for _ in range(parts)]
        removed = [
            np.empty(3 * (cuts[k + 1] - cuts[k]) + 16 if self.tracking else 0, dtype=np.int64) for k in range(parts)
        ]
        errors: list[BaseException] = []

        def run(k: int) -> None:
            try:
                share = -1 if limit < 0 else limit * (cuts[k + 1] - cuts[k]) // max(m, 1)
                _rk.lawson_region(
                    self.T,
                    self.H,
                    self.fixed,
                    self.made,
                    self.xy,
                    self.stack,
                    self.instack,
                    self.signs,
                    removed[k],
                    deferred,
                    cuts[k],
                    cuts[k + 1],
                    int(self.tracking),
                    share,
                    outs[k],
                )
            except BaseException as exc:  # noqa: BLE001 - re-raised in the calling thread
                errors.append(exc)

        workers = (
            [threading.Thread(target=run, args=(k,), name=f"delcheck-flips-{k}") for k in range(1, parts)]
            if threaded
            else []
        )
        for worker in workers:
            worker.start()
        for k in range(1 if threaded else parts):
            run(k)
        for worker in workers:
            worker.join()
        if errors:
            raise errors[0]
        ctl[_rk.FLIPS] += sum(int(out[0]) for out in outs)
        nrem = int(ctl[_rk.NREMOVED])
        for k in range(parts):
            got = int(outs[k][2])
            self.removed[nrem : nrem + got] = removed[k][:got]
            nrem += got
        ctl[_rk.NREMOVED] = nrem
        _rk.seed_deferred(
            self.stack,
            self.instack,
            ctl,
            deferred,
            np.array([[3 * cuts[k], outs[k][1]] for k in range(parts)], dtype=np.int64),
        )
        if any(int(out[3]) == _rk.OVER_LIMIT for out in outs):
            ctl[_rk.STATUS] = _rk.OVER_LIMIT
            return False
        return True

    def lawson(self, limit: int = -1) -> bool:
        """Run the compiled flip loop until the stack is empty, deciding sentinels exactly.

        With ``limit`` >= 0, stop early when more flips than that are done or
        foreseen (see :func:`delcheck._repair_kernels.lawson`) and return
        False; calling again (without a limit) goes on where it stopped.
        """
        ctl = self.ctl
        ctl[_rk.LIMIT] = limit
        if self._regions is not None and ctl[_rk.SEED] == _rk.SEED_SIGNS:
            if not self._first_pass_in_regions(limit):
                return False
        res_e, res_quad, res_sign = self._resolved
        while True:
            ctl[_rk.M3] = 3 * self.m
            npend = int(
                _rk.lawson(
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
                    res_e,
                    res_quad,
                    res_sign,
                    self.pend_e,
                    self.pend_quad,
                )
            )
            if npend:
                self.exact_fallbacks += npend
                res_e = self.pend_e[:npend].copy()
                res_quad = self.pend_quad[:npend].copy()
                a, b, c, d = (res_quad[:, i] for i in range(4))
                P = self.points
                res_sign = incircle(P[c], P[a], P[b], P[d]).astype(np.int8)
            else:
                res_e, res_quad, res_sign = (
                    np.zeros(0, dtype=np.int64),
                    np.zeros((0, 4), dtype=np.int64),
                    np.zeros(0, dtype=np.int8),
                )
            if ctl[_rk.STATUS] == _rk.OVER_LIMIT:
                self._resolved = (res_e, res_quad, res_sign)
                return False
            if npend == 0 and self.sp == 0:
                self._resolved = (res_e, res_quad, res_sign)
                return True

    # -- topology helpers (Python level) -----------------------------------
    def succ(self, e: int) -> int:
        """The boundary half-edge leaving the end of boundary half-edge ``e``."""
        H = self.H
        f = _nx_py(e)
        while H[f] >= 0:
            f = _nx_py(int(H[f]))
        return f

    def pred(self, e: int) -> int:
        """The boundary half-edge entering the start of boundary half-edge ``e``."""
        H = self.H
        g = _pv_py(e)
        while H[g] >= 0:
            g = _pv_py(int(H[g]))
        return g

    @property
    def xy_lists(self) -> tuple[list[float], list[float]]:
        """Coordinates as Python floats, for the scalar predicate (no numpy overflow warnings)."""
        if self._xy_lists is None:
            self._xy_lists = (self.px.tolist(), self.py.tolist())
        return self._xy_lists

    def orient(self, a: int, b: int, c: int) -> int:
        px, py = self.xy_lists
        return orient2d_scalar(px[a], py[a], px[b], py[b], px[c], py[c])

    def replace(self, old_slots, new_tris, inner_fixed=None, outside_flags=None) -> list[int]:
        """Replace triangles ``old_slots`` by ``new_tris`` (CCW vertex triples).

        The first ``len(old_slots)`` new triangles reuse the old slots, the rest
        are appended. Twins across the region's outer edges are kept (with their
        fixed flag); edges between new triangles are linked, and an edge with no
        partner is boundary. ``inner_fixed`` maps an undirected new edge
        ``(min, max)`` to its fixed flag (default 0). Returns the new half-edges.
        """
        T, H, fixed = self.T, self.H, self.fixed
        inner_fixed = inner_fixed or {}
        old = set(old_slots)
        outer = {}
        for t in old_slots:
            for e in range(3 * t, 3 * t + 3):
                tw = int(H[e])
                if tw >= 0 and tw // 3 in old:
                    continue
                outer[(int(T[e]), int(T[_nx_py(e)]))] = (tw, int(fixed[e]))
        self.reserve(len(new_tris) - len(old_slots))
        T, H, fixed = self.T, self.H, self.fixed
        slots = list(old_slots)
        while len(slots) < len(new_tris):
            slots.append(self.m)
            self.m += 1
        new_edges = {}
        for i, (t, tri) in enumerate(zip(slots, new_tris)):
            for k in range(3):
                T[3 * t + k] = tri[k]
            if outside_flags is not None:
                self.outside[t] = outside_flags[i]
            for k in range(3):
                new_edges[(tri[k], tri[(k + 1) % 3])] = 3 * t + k
        out = []
        for (u, v), x in new_edges.items():
            out.append(x)
            if (u, v) in outer:
                tw, f = outer[(u, v)]
                H[x] = tw
                if tw >= 0:
                    H[tw] = x
                fixed[x] = f
                self.instack[x] = 0
            else:
                y = new_edges.get((v, u), -1)
                H[x] = y
                fixed[x] = inner_fixed.get((min(u, v), max(u, v)), 0)
                self.instack[x] = 0
        return out


def _nx_py(e: int) -> int:
    return e - 2 if e % 3 == 2 else e + 1


def _pv_py(e: int) -> int:
    return e + 2 if e % 3 == 0 else e - 1


# ---------------------------------------------------------------------------
# Reference flip loop (pure Python, exact), for tests of the kernel


def _lawson_reference(points, triangles, halfedges=None, fixed=None):
    """The same Lawson loop as :func:`delcheck._repair_kernels.lawson` (all edges queued), in pure Python.

    Slow; exists so tests can compare the compiled kernel with an obviously
    equivalent implementation (same stack discipline, hence the same result).

    Parameters
    ----------
    points : ndarray (n, 2)
    triangles : ndarray (m, 3), CCW
    halfedges : ndarray (3m,), optional
    fixed : ndarray of bool (3m,), optional
        Half-edges that must not be flipped.

    Returns
    -------
    triangles : ndarray (m, 3)
    flips : int
    """
    from .mesh import pair_halfedges

    points = np.asarray(points, dtype=np.float64)
    T = np.asarray(triangles, dtype=np.int64).reshape(-1).copy()
    H = (
        pair_halfedges(T.reshape(-1, 3), len(points)).halfedges
        if halfedges is None
        else np.asarray(halfedges, dtype=np.int64)
    ).copy()
    F = np.zeros(len(T), dtype=np.uint8) if fixed is None else np.asarray(fixed, dtype=np.uint8).copy()
    T, H, F = T.tolist(), H.tolist(), F.tolist()
    instack = [0] * len(T)
    stack = [e for e in range(len(T)) if H[e] > e and not F[e] and not F[H[e]]]
    for e in stack:
        instack[e] = 1

    def push(e):
        t = H[e]
        if t < 0 or F[e] or instack[e] or instack[t]:
            return
        instack[e] = 1
        stack.append(e)

    flips = 0
    while stack:
        e = stack.pop()
        instack[e] = 0
        tw = H[e]
        if tw < 0 or F[e]:
            continue
        a, b, c, d = T[e], T[_nx_py(e)], T[_pv_py(e)], T[_pv_py(tw)]
        s = int(incircle(points[c], points[a], points[b], points[d]))
        if s <= 0:
            continue
        al, ar, br, bl = _nx_py(e), _pv_py(e), _nx_py(tw), _pv_py(tw)
        p0, p1 = T[ar], T[bl]
        T[e], T[tw] = p1, p0
        hbl, har, fbl, far = H[bl], H[ar], F[bl], F[ar]
        H[e] = hbl
        if hbl >= 0:
            H[hbl] = e
        F[e] = fbl
        H[tw] = har
        if har >= 0:
            H[har] = tw
        F[tw] = far
        H[ar], H[bl] = bl, ar
        F[ar] = F[bl] = 0
        for x in (e, al, tw, br):
            push(x)
        flips += 1
    return np.array(T, dtype=np.int64).reshape(-1, 3), flips


def _lawson(points, triangles, halfedges=None, fixed=None):
    """The compiled flip loop from a full check; same interface as :func:`_lawson_reference`."""
    from .mesh import pair_halfedges

    points = np.asarray(points, dtype=np.float64)
    tris = np.asarray(triangles, dtype=np.int64).reshape(-1, 3)
    H = pair_halfedges(tris, len(points)).halfedges if halfedges is None else np.asarray(halfedges, np.int64)
    w = _Work(points, tris, H, len(tris))
    if fixed is not None:
        w.fixed[: 3 * len(tris)] = np.asarray(fixed, dtype=np.uint8)
    w.push_all()
    w.lawson()
    return w.triangles(), w.flips


# ---------------------------------------------------------------------------
# Steps


def _hilbert_order(points: np.ndarray, ids: np.ndarray) -> np.ndarray:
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


def _fill_hull(w: _Work, mark_outside: bool) -> tuple[bool, int]:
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
            a, b, c = int(w.T[e1]), int(w.T[_nx_py(e1)]), int(w.T[_nx_py(e2)])
            if a == c or w.orient(a, b, c) >= 0:
                continue
            if len(starts.get(b, ())) > 1:  # a pinch vertex: other boundary edges may cut in
                continue
            if blocked(a, b, c):
                continue
            closing = next((x for x in starts.get(c, ()) if int(w.T[_nx_py(x)]) == a), -1)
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
        a, b, c = int(w.T[e]), int(w.T[_nx_py(e)]), int(w.T[_nx_py(w.succ(e))])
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


def _walk_py(w: _Work, t: int, v: int, seed: int, max_steps: int):
    """:func:`delcheck._repair_kernels.walk` with Python-exact orientation (for undecided kernels)."""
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
            a, b = int(T[e]), int(T[_nx_py(e)])
            o = orient2d_scalar(px[a], py[a], px[b], py[b], qx, qy)
            if o < 0:
                tw = int(H[e])
                if tw < 0:
                    return 2, e, seed
                came, t, moved = tw, tw // 3, True
                break
            if o == 0:
                zeros, zero_e = zeros + 1, e
        if not moved:
            if zeros == 0:
                return 0, base, seed
            return (1 if zeros == 1 else 5), zero_e, seed
    return 4, -1, seed


def _locate_brute(w: _Work, v: int):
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
        return 2, -1
    t = int(hit[0])
    zeros = np.flatnonzero(o[t] == 0)
    if len(zeros) == 0:
        return 0, 3 * t
    if len(zeros) == 1:
        return 1, 3 * t + int(zeros[0])
    return 5, 3 * t + int(zeros[0])


def _extend_hull(w: _Work, e0: int, v: int) -> list[int]:
    """Join ``v`` (outside a convex boundary, right of boundary half-edge ``e0``) to all hull edges it sees."""
    T = w.T
    first = e0
    while True:
        g = w.pred(first)
        if g == e0 or w.orient(int(T[g]), int(T[_nx_py(g)]), v) >= 0:
            break
        first = g
    chain = [first]
    while True:
        x = w.succ(chain[-1])
        if x == first or w.orient(int(T[x]), int(T[_nx_py(x)]), v) >= 0:
            break
        chain.append(x)
    w.reserve(len(chain))
    T, H = w.T, w.H
    out = []
    prev_spoke = -1
    for x in chain:
        u, vv = int(T[x]), int(T[_nx_py(x)])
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


# ---------------------------------------------------------------------------
# The entry point


def _duplicate_groups(points: np.ndarray) -> np.ndarray:
    n = len(points)
    order = np.lexsort((np.arange(n), points[:, 1], points[:, 0]))
    sp = points[order]
    new_group = np.r_[True, (sp[1:] != sp[:-1]).any(axis=1)] if n else np.zeros(0, dtype=bool)
    group_id = np.cumsum(new_group) - 1
    representative = order[np.flatnonzero(new_group)][group_id]
    vertex_map = np.empty(n, dtype=np.int64)
    vertex_map[order] = representative
    return vertex_map


def _sweep_py(order: list[int], px, py) -> list[tuple[int, int, int]]:
    """Pure-Python x-sorted sweep triangulation (the kernel's fallback), CCW triangles."""
    o = lambda a, b, c: orient2d_scalar(px[a], py[a], px[b], py[b], px[c], py[c])  # noqa: E731
    k = 2
    while k < len(order) and o(order[0], order[1], order[k]) == 0:
        k += 1
    chain, apex = order[:k], order[k]
    s = o(order[0], order[1], apex)
    tris = [((chain[i], chain[i + 1], apex) if s > 0 else (chain[i + 1], chain[i], apex)) for i in range(k - 1)]
    hull = chain + [apex] if s > 0 else chain[::-1] + [apex]
    for p in order[k + 1 :]:
        h = len(hull)
        vis = [o(hull[i], hull[(i + 1) % h], p) < 0 for i in range(h)]
        start = next(i for i in range(h) if vis[i] and not vis[i - 1])
        hull = hull[start:] + hull[:start]
        nvis = sum(vis)
        for i in range(nvis):
            tris.append((hull[i + 1], hull[i], p))
        hull = [hull[0], p] + hull[nvis:]
    return tris


def _build(points: np.ndarray, ids: np.ndarray) -> _Work:
    """A Delaunay triangulation of the points ``ids`` (distinct).

    Incremental insertion (:func:`delcheck._repair_kernels.rebuild`); when an
    exact kernel was undecided there, an x-sorted sweep and Lawson flips,
    which settle such calls in Python.
    """
    if len(ids) < 3:
        raise InvalidMeshError(f"cannot triangulate {len(ids)} distinct points: at least 3 are needed")
    n = len(ids)
    px = np.ascontiguousarray(points[:, 0], dtype=np.float64)
    py = np.ascontiguousarray(points[:, 1], dtype=np.float64)
    T, H, m, order, _, status, _ = _rebuild_raw(px, py, ids)
    if status == _rk.BUILD_OK:
        tri, keys = _rk.finish(T, H, m, order, np.int64(max(len(points), 1)))
        w = _Work(points, tri, None, len(tri))
        w.H = None  # twins are not linked; the edges are only counted
        w.edges = len(keys)
        return w
    if status == _rk.BUILD_COLLINEAR:
        raise InvalidMeshError("all points are collinear: there is no 2D triangulation")
    w = _Work(points, np.zeros((0, 3), dtype=np.int64), np.zeros(0, dtype=np.int64), 2 * n)
    w.exact_fallbacks += 1  # an exact kernel was undecided
    order = ids[np.lexsort((points[ids, 1], points[ids, 0]))]
    w.H[:] = -1  # the sweep links twins only; every other half-edge is boundary
    m = int(_rk.sweep(order, w.px, w.py, w.T, w.H))
    if m == -2:
        raise InvalidMeshError("all points are collinear: there is no 2D triangulation")
    if m == -1:
        w.exact_fallbacks += 1
        tris = np.array(_sweep_py(order.tolist(), *w.xy_lists), dtype=np.int64)
        if not len(tris):
            raise InvalidMeshError("all points are collinear: there is no 2D triangulation")
        from .mesh import pair_halfedges

        m = len(tris)
        w.T[: 3 * m] = tris.reshape(-1)
        w.H[: 3 * m] = pair_halfedges(tris, len(points)).halfedges
    w.m = m
    w.push_all()
    w.lawson()
    return w


def _sorted_unique(keys: np.ndarray) -> np.ndarray:
    """``np.unique`` by sorting (much faster than numpy 2.4's hash-based unique on int64)."""
    k = np.sort(keys)
    return k[np.r_[True, k[1:] != k[:-1]]] if len(k) else k


def _member(keys: np.ndarray, sorted_set: np.ndarray) -> np.ndarray:
    """``np.isin(keys, sorted_set)`` for a sorted, duplicate-free ``sorted_set``."""
    if len(sorted_set) == 0:
        return np.zeros(len(keys), dtype=bool)
    i = np.minimum(np.searchsorted(sorted_set, keys), len(sorted_set) - 1)
    return sorted_set[i] == keys


def _sort3(tris: np.ndarray) -> np.ndarray:
    """Each row of an (m, 3) integer array sorted ascending (a sorting network, no per-row sort)."""
    a, b, c = tris[:, 0], tris[:, 1], tris[:, 2]
    lo = np.minimum(np.minimum(a, b), c)
    hi = np.maximum(np.maximum(a, b), c)
    return np.stack([lo, a + b + c - lo - hi, hi], axis=1)


def _halfedge_keys(tris: np.ndarray, n: int) -> np.ndarray:
    a = tris.reshape(-1)
    b = tris[:, [1, 2, 0]].reshape(-1)
    return np.minimum(a, b) * np.int64(max(n, 1)) + np.maximum(a, b)


def _common_count(a: np.ndarray, b: np.ndarray) -> int:
    """How many values two duplicate-free arrays share (one sort, no random access)."""
    if len(a) == 0 or len(b) == 0:
        return 0
    c = np.sort(np.concatenate([a, b]))
    return int(np.count_nonzero(c[1:] == c[:-1]))


def _source_map(out: np.ndarray, inp: np.ndarray) -> np.ndarray:
    """For each row of ``out``, the first row of ``inp`` with the same vertex set, or -1."""
    src = np.full(len(out), -1, dtype=np.int64)
    if len(out) == 0 or len(inp) == 0:
        return src
    allr = _sort3(np.vstack([inp, out]))
    n = int(allr.max()) + 1
    if n < (1 << 21):
        key = (allr[:, 0] * n + allr[:, 1]) * n + allr[:, 2]
        order = np.argsort(key)
        sk = key[order]
        new = np.r_[True, sk[1:] != sk[:-1]]
    else:
        order = np.lexsort((allr[:, 2], allr[:, 1], allr[:, 0]))
        srt = allr[order]
        new = np.r_[True, (srt[1:] != srt[:-1]).any(axis=1)]
    first = np.minimum.reduceat(order, np.flatnonzero(new))  # the smallest row index of each group
    rows = np.empty(len(allr), dtype=np.int64)
    rows[order] = first[np.cumsum(new) - 1]
    r = rows[len(inp) :]
    hit = r < len(inp)
    src[hit] = r[hit]
    return src


def _stats_in_place(w: _Work, keep: np.ndarray, tris_in: np.ndarray, n: int) -> tuple[np.ndarray, int]:
    """``source_triangles`` and ``edges_changed`` when input triangles kept their slots."""
    src, changed = _rk.stats_in_place(
        w.T, w.H, np.ascontiguousarray(keep), np.ascontiguousarray(tris_in, np.int64), np.int64(max(n, 1))
    )
    return src, int(changed)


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
    """
    return _repair(points, triangles, lines, mode=mode, rebuild=rebuild, merge_duplicates=merge_duplicates)


def _repair(points, triangles, lines, *, mode, rebuild, merge_duplicates, meanwhile=None) -> RepairResult:
    """:func:`repair`; ``meanwhile(result)``, when given, runs once the result is final.

    On a large result with a second core idle, ``meanwhile`` runs while the
    self-check does (in another thread); otherwise after it has passed. Either
    way :func:`repair` raises as usual when the check fails, once both are
    done, so ``meanwhile`` must leave nothing behind that the caller cannot
    undo (:func:`repair_file` writes a temporary file).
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
    expected_unused: np.ndarray | None = None
    flipped = None  # see _Outcome.flipped
    hull_keys = None  # the input's boundary half-edges, when they are its convex hull
    stats = None  # () -> (source_triangles, edges_changed), when not computed yet
    clock = [time.perf_counter()]

    def lap(name):
        now = time.perf_counter()
        result.timings[name] = result.timings.get(name, 0.0) + now - clock[0]
        clock[0] = now

    if len(tris_in) == 0 or rebuild:
        w, vertex_map = _rebuild(points, tris_in, lines_in)
        result.rebuilt = True
        result.rebuild_reason = "rebuild requested" if len(tris_in) else "no triangles: built from the points"
        out_lines = np.zeros((0, 2), dtype=np.int64)
    else:
        from .engine import fast_kernels
        from .validity import validate

        far_hint = (
            len(tris_in) >= FAR_MIN_TRIANGLES
            and mode == "delaunay"
            and not merge_duplicates
            and fast_kernels(len(tris_in)) is not None
            and _looks_far(points, tris_in)
        )
        second = _Speculation.available()
        speculation = _Speculation(points) if far_hint and second else None
        try:
            # A far input's in-circle signs are computed later, if at all (see _repair_in_place).
            # The check's two threads only on a free core (not the speculation's): split over
            # one busy core, a step waits for its slower half.
            validation = validate(
                points,
                tris_in,
                merge_duplicates=merge_duplicates,
                signs=not far_hint,
                parts=2 if second and speculation is None else 1,
            )
            lap("validate")
            errors = [f for f in validation.findings if f.severity == ERROR]
            if errors or validation.mesh is None:
                first = errors[0] if errors else None
                raise InvalidMeshError(f"{first.code}: {first.message}" if first else "the input is not a valid mesh")
            result.findings = list(validation.findings)
            vertex_map = validation.vertex_map
            mesh = validation.mesh
            if (
                mode == "delaunay"
                and validation.boundary_is_convex_hull
                and (not merge_duplicates or bool((vertex_map == np.arange(n)).all()))
            ):
                # (taken before the flips, which may work in the mesh's own arrays)
                hull_keys = _boundary_keys(mesh.triangles, mesh.halfedges, n)
            # The validated triangles are the input's unless vertices were merged or triangles reoriented.
            same = (not merge_duplicates or bool((vertex_map == np.arange(n)).all())) and not any(
                f.code == "reoriented_triangles" for f in validation.findings
            )
            repaired = _repair_in_place(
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
        finally:
            if speculation is not None:
                speculation.stop()
        if isinstance(repaired, str):
            w, vertex_map = _rebuild(points, tris_in, np.zeros((0, 2), dtype=np.int64), stand_in=vertex_map)
            result.rebuilt = True
            result.rebuild_reason = repaired
            out_lines = np.zeros((0, 2), dtype=np.int64)

    lap("repair")
    result.vertex_map = vertex_map
    if not result.rebuilt:
        outcome = repaired
        out = outcome.triangles
        result.triangles = out
        result.lines = outcome.lines
        expected_unused = outcome.expected_unused
        result.flips = outcome.flips
        result.exact_fallbacks = outcome.exact_fallbacks
        result.triangles_added = len(out) - len(tris_in)
        if outcome.all_used:
            result.unused_points = np.zeros(0, dtype=np.int64)
        else:
            used = np.zeros(n, dtype=bool)
            used[out.reshape(-1)] = True
            result.unused_points = np.flatnonzero(~used & (vertex_map == np.arange(n)))
        # Input vertices are never dropped: the inserted ones are the unused ones now used.
        result.inserted_points = len(validation.unused_points) - len(result.unused_points)
        stats = outcome.stats
        flipped = outcome.flipped
    else:
        keep = ~w.outside[: w.m]
        out = w.triangles() if keep.all() else w.T[: 3 * w.m].reshape(-1, 3)[keep]
        result.triangles = out
        result.lines = out_lines
        result.flips = w.flips
        result.exact_fallbacks = w.exact_fallbacks
        used = np.zeros(n, dtype=bool)
        used[out.reshape(-1)] = True
        result.unused_points = np.flatnonzero(~used & (vertex_map == np.arange(n)))
        result.triangles_added = len(out)
        valid_rows = np.flatnonzero(((tris_in >= 0) & (tris_in < n)).all(axis=1))
        mapped_in = vertex_map[tris_in[valid_rows]]
        used_in = np.zeros(n, dtype=bool)
        used_in[mapped_in.reshape(-1)] = True
        result.inserted_points = int(np.count_nonzero(used & ~used_in))
        src = _source_map(out, mapped_in)
        result.source_triangles = np.where(src >= 0, valid_rows[np.maximum(src, 0)], -1) if len(valid_rows) else src
        if len(mapped_in):
            new_keys = _sorted_unique(_halfedge_keys(out, n))
            old_keys = _sorted_unique(_halfedge_keys(mapped_in, n))
            result.edges_changed = len(new_keys) - _common_count(new_keys, old_keys)
        elif w.edges is not None:  # every edge is new
            result.edges_changed = w.edges
        else:  # every edge is new: (3 m + boundary edges) / 2
            result.edges_changed = (3 * w.m + int(np.count_nonzero(w.H[: 3 * w.m] < 0))) // 2

    lap("stats")

    beside = len(out) >= FAR_MIN_TRIANGLES and _Speculation.available()

    def self_check():
        # Its compiled pass in two threads when a core is free (the write beside it is short).
        _self_check(result, merge_duplicates, expected_unused, hull_keys, parts=2 if beside else 1, flipped=flipped)

    if beside:
        # The check in a second thread (its kernels release the GIL); here, meanwhile,
        # the statistics and ``meanwhile`` (the write).
        check = _Background(self_check, "delcheck-check")
        try:
            if stats is not None:
                result.source_triangles, result.edges_changed = stats()
            lap("stats")
            if meanwhile is not None:
                meanwhile(result)
                lap("write")
        finally:
            check.join()
        check.result()  # raises the check's failure
        lap("self_check")  # (waiting for it)
        result.timings["self_check"] = check.seconds
    else:
        if stats is not None:
            result.source_triangles, result.edges_changed = stats()
        lap("stats")
        self_check()
        lap("self_check")
        if meanwhile is not None:
            meanwhile(result)
            lap("write")
    result.seconds = time.perf_counter() - started
    return result


class _Background:
    """``fn()`` in a second thread (compiled kernels release the GIL); :meth:`result` re-raises."""

    def __init__(self, fn, name: str):
        import threading

        self._out = self._exc = None
        self.seconds = 0.0

        def run():
            t = time.perf_counter()
            try:
                self._out = fn()
            except BaseException as exc:  # noqa: BLE001 - re-raised by result()
                self._exc = exc
            self.seconds = time.perf_counter() - t

        self._thread = threading.Thread(target=run, name=name, daemon=True)
        self._thread.start()

    def join(self) -> None:
        self._thread.join()

    def result(self):
        self._thread.join()
        if self._exc is not None:
            raise self._exc
        return self._out


def _rebuild(points, tris_in, lines_in, stand_in=None):
    """The Delaunay triangulation of the points alone, one vertex per point.

    Repeated coordinates are one point (the point set is a set): the copy
    ``stand_in`` (a validation's ``vertex_map``) names is triangulated, by
    default the lowest-numbered one, and the others are left unused (as
    Qhull and Triangle leave them). Returns the work and the vertex map.
    """
    if len(lines_in):
        raise UsageError(
            "a rebuild from the points cannot keep constraint segments (lines); "
            "repair the connectivity or drop the lines"
        )
    if not np.isfinite(points).all():
        bad = int(np.count_nonzero(~np.isfinite(points).all(axis=1)))
        raise InvalidMeshError(f"{bad} vertices have NaN or infinite coordinates")
    n = len(points)
    vertex_map = _duplicate_groups(points) if stand_in is None else stand_in
    reps = np.flatnonzero(vertex_map == np.arange(n))
    return _build(points, reps), vertex_map


@dataclass
class _Outcome:
    """What :func:`_repair_in_place` produced."""

    triangles: np.ndarray
    lines: np.ndarray
    expected_unused: np.ndarray
    flips: int
    exact_fallbacks: int
    all_used: bool  # the result uses exactly the input's vertices (nothing was inserted)
    stats: object  # () -> (source_triangles, edges_changed)
    # When flips alone made ``triangles`` from the validated input: (their twins, (the input's
    # triangles, its exact in-circle signs)), for :func:`_check_flips`.
    flipped: tuple | None = None


# The far-from-Delaunay path (see _repair_in_place): meshes at least this large
# (smaller ones flip fast anyway), and the flip budget per vertex before switching.
FAR_MIN_TRIANGLES = 200_000
FAR_FLIPS_PER_VERTEX = 2.5
# Rebuild at once, without trying flips first, when more than FAR_OBTUSE_FRACTION
# of a sample of the input triangles has an angle above 150 degrees and at least
# FAR_FAILING_FRACTION of the interior edges fail the in-circle test. (Delaunay
# triangulations of real point sets have few such triangles: 0.7% in the random
# 1M benchmark, 6% with 10% of its edges flipped, 99.6% in its x-sorted sweep.)
FAR_OBTUSE_FRACTION = 0.25
FAR_FAILING_FRACTION = 0.10
FAR_SAMPLE = 4096


def _sample_failing(points: np.ndarray, triangles: np.ndarray, halfedges: np.ndarray) -> float:
    """The fraction of the interior edges of a sample of the triangles that fail the exact in-circle test.

    The sample is :func:`_looks_far`'s (deterministic); each interior edge of a
    sampled triangle counts once per sampled triangle it bounds.
    """
    m = len(triangles)
    t = np.linspace(0, m - 1, min(FAR_SAMPLE, m)).astype(np.int64)
    e = (3 * t[:, None] + np.arange(3)).reshape(-1)
    tw = halfedges[e]
    e, tw = e[tw >= 0], tw[tw >= 0]
    if not len(e):
        return 0.0
    flat = triangles.reshape(-1)
    a, b = flat[e], flat[np.where(e % 3 == 2, e - 2, e + 1)]
    c = flat[np.where(e % 3 == 0, e + 2, e - 1)]  # the third vertex of e's triangle
    d = flat[np.where(tw % 3 == 0, tw + 2, tw - 1)]  # the third vertex of the twin's
    failing = incircle(points[a], points[b], points[c], points[d]) > 0
    return float(np.count_nonzero(failing)) / len(e)


def _looks_far(points: np.ndarray, triangles: np.ndarray) -> bool:
    """Does a sample of the triangles have many angles above 150 degrees? (A deterministic hint.)"""
    m = len(triangles)
    t = triangles[np.linspace(0, m - 1, min(FAR_SAMPLE, m)).astype(np.int64)]
    if not len(t) or t.min() < 0 or t.max() >= len(points):
        return False  # invalid: validation will say so
    with np.errstate(all="ignore"):
        a, b, c = points[t[:, 0]], points[t[:, 1]], points[t[:, 2]]
        sq = np.sort(np.stack([((b - c) ** 2).sum(1), ((c - a) ** 2).sum(1), ((a - b) ** 2).sum(1)], 1), 1)
        # the angle opposite the longest side is above 150 degrees: its cosine is below -cos(30)
        obtuse = sq[:, 0] + sq[:, 1] - sq[:, 2] < -np.sqrt(3.0) * np.sqrt(sq[:, 0] * sq[:, 1])
    return bool(np.count_nonzero(obtuse) > FAR_OBTUSE_FRACTION * len(t))


def _repair_in_place(
    points, mesh, validation, lines_in, vertex_map, constrained, speculation=None, original=None, far_hint=False
):
    """Steps 1-3 on a valid mesh. Returns an :class:`_Outcome`, or a rebuild reason.

    When the mesh only needs flips (it covers the convex hull and uses every
    point), the loop starts from the edges the check found failing, and the
    flips are tracked for the statistics. On a large mesh far from Delaunay
    (``far_hint`` from :func:`_looks_far` and many failing edges, or the
    flips foreseen exceed :data:`FAR_FLIPS_PER_VERTEX` per vertex) the
    Delaunay triangulation is built from the points instead and put into the
    input's slots (:func:`_place_rebuilt`): when that build met no cocircular
    quadruple, the Delaunay triangulation is unique, so it is exactly what the
    flips would have reached; otherwise the input's Delaunay edges are brought
    into it. (Each choice depends on the input alone: the output is
    deterministic.)
    ``speculation``: a :class:`_Speculation`, stopped as soon as it is not needed.
    ``original``: when not None, an array equal to ``mesh.triangles`` (the
    same rows, in the same vertex order), kept intact for the statistics, so
    that the flips may work in the mesh's own arrays.
    """
    n = len(points)
    tris = mesh.triangles
    m = len(tris)
    unused = validation.unused_points
    signs = validation.halfedge_signs
    sampled = False  # the signs are a placeholder: the far path was chosen on a sample's signs
    if signs is None and m >= FAR_MIN_TRIANGLES:
        from .engine import fast_kernels

        fast = fast_kernels(m)
        if fast is not None:

            def exact_signs():
                return fast.incircle_halfedges_fast(points, tris, mesh.halfedges)

            if (
                far_hint
                and not constrained
                and not len(unused)
                and validation.boundary_is_convex_hull
                and _sample_failing(points, tris, mesh.halfedges) >= FAR_FAILING_FRACTION
            ):
                # Skipped by the validation (far_hint): the rebuild needs no signs unless it met
                # cocircular points; the flips, if it fails, get them then.
                signs = np.full(3 * m, -1, dtype=np.int8)
                sampled = True
            else:
                # Skipped (far_hint), or the check took its step-by-step path (a clockwise
                # triangle, or a vertex of very high degree): for the queue and the far path.
                signs = exact_signs()
    plain = not constrained and not len(unused) and validation.boundary_is_convex_hull and signs is not None
    if plain:  # flips only, in the mesh's arrays
        if original is None:
            original = tris.copy()
        w = _Work(points, tris, mesh.halfedges, m, adopt=True)
        flags = _rk.edge_flags(mesh.halfedges, signs) if m >= FAR_MIN_TRIANGLES else None
        tris = original
    else:
        w = _Work(points, tris, mesh.halfedges, m + 2 * len(unused) + 16)

    line_set: set[tuple[int, int]] = set()
    if constrained and len(lines_in):
        a, b = vertex_map[lines_in[:, 0]], vertex_map[lines_in[:, 1]]
        if (a == b).any():
            raise InvalidMeshError(f"{int((a == b).sum())} line cells join vertices that were merged into one")
        keys = _sorted_unique(np.minimum(a, b) * np.int64(n) + np.maximum(a, b))
        he_keys = _halfedge_keys(tris, n)
        missing = keys[~_member(keys, _sorted_unique(he_keys))]
        if len(missing):
            i, j = int(missing[0] // n), int(missing[0] % n)
            raise InvalidMeshError(
                f"{len(missing)} constraint segments are not edges of the triangulation, e.g. ({i}, {j}); "
                "repair does not insert segments"
            )
        w.fixed[: 3 * m] = _member(he_keys, keys).astype(np.uint8)
        line_set = {(int(k // n), int(k % n)) for k in keys}

    convex_fill = True  # the (filled) domain is one convex loop: walks cannot get stuck
    if not constrained:
        if not validation.boundary_is_convex_hull or len(unused):
            complete, loops = _fill_hull(w, mark_outside=False)
            if not complete:
                return "the boundary could not be closed to the convex hull by ears: rebuilt from the points"
            if loops > 1:
                return f"the mesh has {loops} separate components: rebuilt from the points"
    elif len(unused):
        m0 = w.m
        complete, loops = _fill_hull(w, mark_outside=True)
        convex_fill = complete and loops == 1
        # Nothing outside the domain is ever flipped, nor the domain's boundary.
        fill = np.arange(3 * m0, 3 * w.m)
        w.fixed[fill] = 1
        tw = w.H[fill]
        w.fixed[tw[tw >= 0]] = 1

    only_flips = w.m == m and not len(unused)
    if signs is not None and w.m == m:
        w.push_failing(signs)
    else:
        w.push_all()
    no_lines = np.zeros((0, 2), dtype=np.int64)
    if only_flips:
        w.start_tracking()
        if sampled:
            placed = _place_rebuilt(
                points,
                tris,
                flags,
                vertex_map,
                w,
                speculation,
                exact_flags=lambda: _rk.edge_flags(mesh.halfedges, exact_signs()),
            )
            if placed is not None:
                return placed
            signs = exact_signs()  # the flips after all, from the failing edges
            w.push_failing(signs)
        elif plain and flags is not None:
            w.split_first_pass(threaded=speculation is None and _Speculation.available())
            failing = np.count_nonzero(signs == 1)
            if (far_hint and failing >= FAR_FAILING_FRACTION * 1.5 * m) or not w.lawson(
                limit=int(FAR_FLIPS_PER_VERTEX * (m + 2) // 2)
            ):
                placed = _place_rebuilt(points, tris, flags, vertex_map, w, speculation)
                if placed is not None:
                    return placed
        if speculation is not None:
            speculation.stop()
        w.lawson()
        T = w.T[: 3 * w.m]
        out_lines = np.array(sorted(line_set), dtype=np.int64).reshape(-1, 2) if constrained else no_lines
        return _Outcome(
            T.reshape(-1, 3),
            out_lines,
            np.zeros(0, dtype=np.int64),
            w.flips,
            w.exact_fallbacks,
            True,
            lambda: _flip_stats(w, tris, n),
            flipped=(w.H[: 3 * w.m], (tris, signs)) if plain else None,
        )

    if speculation is not None:
        speculation.stop()
    w.lawson()
    outside_points = []
    if len(unused):
        outside_points = _insert(w, _hilbert_order(points, unused), constrained, convex_fill, line_set)
    out_lines = np.array(sorted(line_set), dtype=np.int64).reshape(-1, 2) if constrained else no_lines
    keep = ~w.outside[: w.m]
    out = w.triangles() if keep.all() else w.T[: 3 * w.m].reshape(-1, 3)[keep]
    return _Outcome(
        out,
        out_lines,
        np.array(sorted(outside_points), dtype=np.int64),
        w.flips,
        w.exact_fallbacks,
        False,
        lambda: _stats_in_place(w, keep, tris, n),
    )


def _flip_stats(w: _Work, tris_in: np.ndarray, n: int) -> tuple[np.ndarray, int]:
    # The flip loop is done: its queue flags (all 0 again) and its stack are free to hold the results
    # (fresh arrays of this size cost page faults).
    src = w.stack[: w.m]
    changed = _rk.flip_stats(
        w.T,
        w.H,
        w.made,
        w.m,
        np.ascontiguousarray(tris_in, dtype=np.int64),
        w.removed,
        w.ctl[_rk.NREMOVED],
        np.int64(max(n, 1)),
        w.instack[: 3 * w.m],
        src,
    )
    return src, int(changed)


def _cpu_times() -> tuple[float, float] | None:
    """Busy CPU seconds of the machine and of this process so far (``/proc/stat``), or None."""
    import os

    try:
        with open("/proc/stat", "rb") as f:
            fields = f.readline().split()
        ticks = [int(x) for x in fields[1:9]]  # user nice system idle iowait irq softirq steal
        hz = os.sysconf("SC_CLK_TCK")
    except (OSError, ValueError, AttributeError):
        return None
    if not fields or fields[0] != b"cpu" or len(ticks) < 5 or hz <= 0:
        return None
    return (sum(ticks) - ticks[3] - ticks[4]) / hz, time.process_time()


_CPU_SAMPLE = [time.monotonic(), _cpu_times(), None]  # when, cpu times, the answer since


def _others_cores() -> float | None:
    """How many cores other processes kept busy, on average, since the last call (or the import).

    None when unknown; a call less than 0.1 s after the previous one repeats its answer.
    """
    now, sample = time.monotonic(), _cpu_times()
    then, before, answer = _CPU_SAMPLE
    if sample is None or before is None:
        return None
    if now - then < 0.1:
        return answer
    answer = max(0.0, (sample[0] - before[0]) - (sample[1] - before[1])) / (now - then)
    _CPU_SAMPLE[:] = [now, sample, answer]
    return answer


class _Speculation:
    """The Delaunay triangulation of all the points, built in a second thread meanwhile.

    Started before the input is validated, on large inputs that look far
    from Delaunay (:func:`_looks_far`) when a second core is there
    (:meth:`available`), so that the rebuild is ready (or nearly) when the
    validation is. When it is not needed after all, :meth:`stop` cancels it
    (the build checks a flag every 4096 points). It is used only when the
    input has no duplicate points (it triangulates them all), and only where
    the same rebuild would be computed anyway: it changes the time taken,
    never the result. A finished build is also turned into triangles
    (:func:`delcheck._repair_kernels.finish`) there.
    """

    def __init__(self, points: np.ndarray):
        import threading

        n = len(points)
        self.cancel = np.zeros(1, dtype=np.int64)
        px = np.ascontiguousarray(points[:, 0], dtype=np.float64)
        py = np.ascontiguousarray(points[:, 1], dtype=np.float64)
        self._out = None
        self._finished = None

        def run():
            try:
                self._out = _rebuild_raw(px, py, np.arange(n, dtype=np.int64), self.cancel)
                T, H, mm, order, _, status, _ = self._out
                if status == _rk.BUILD_OK:
                    self._finished = _rk.finish(T, H, mm, order, np.int64(max(n, 1)))
            except BaseException:  # noqa: BLE001 - a failed speculation is simply not used
                self._out = self._finished = None

        self._thread = threading.Thread(target=run, name="delcheck-rebuild", daemon=True)
        self._thread.start()

    @staticmethod
    def available() -> bool:
        """Is a second core idle, for a second thread?

        Idle: other processes left at least half a core free beside one for
        this process, since the last look (:func:`_others_cores`); when that
        cannot be measured, the 1-minute load average does. (Two busy
        threads on one free core are slower than one.) The environment variable
        ``DELCHECK_THREADS`` overrides both: ``0`` never, ``2`` whenever
        there are two cores (for measurements on a busy machine).
        """
        import os

        from .engine import threads_setting

        setting = threads_setting()
        if setting == 0:
            return False
        try:
            cores = len(os.sched_getaffinity(0))
        except (AttributeError, OSError):
            cores = os.cpu_count() or 1
        if cores < 2:
            return False
        if setting is not None and setting >= 2:
            return True
        others = _others_cores()
        if others is not None:
            return cores - others - 1 >= 0.5
        try:
            load = os.getloadavg()[0]
        except (AttributeError, OSError):
            load = 0.0
        return load < cores - 0.5

    def result(self):
        """``(build, finished)``: as from :func:`_rebuild_raw` (or None), and its ``finish`` (or None)."""
        self._thread.join()
        return self._out, self._finished

    def stop(self) -> None:
        self.cancel[0] = 1
        self._thread.join()


def _rebuild_raw(px, py, ids, cancel=None):
    """:func:`delcheck._repair_kernels.rebuild`, with int32 triangle arrays when they fit."""
    ids = np.ascontiguousarray(ids, dtype=np.int64)
    index = np.zeros(0, dtype=np.int32 if 6 * len(ids) + 64 < 2**31 else np.int64)
    return _rk.rebuild(px, py, ids, np.zeros(1, dtype=np.int64) if cancel is None else cancel, index)


def _place_rebuilt(points, tris_in, flags, vertex_map, w: _Work, speculation=None, exact_flags=None) -> _Outcome | None:
    """The far path of :func:`_repair_in_place`; None when the flips must go on instead.

    When the build met cocircular points, the Delaunay triangulation is not
    unique: then every input edge that is a Delaunay edge but not in the build
    is brought in by flipping cocircular edges (:func:`_rk.reconcile`), so
    that, as with the flips, every input edge with an empty circle is kept.

    ``flags``: :func:`_rk.edge_flags`. Its failing bits only narrow the
    search (an input edge or triangle that fails is in no Delaunay
    triangulation), except for the cocircular case, which needs them all:
    when ``flags`` was made without the signs, ``exact_flags()`` gives them
    then.
    """
    n = len(points)
    nn = np.int64(max(n, 1))
    reps = np.flatnonzero(vertex_map == np.arange(n))
    built, finished = speculation.result() if speculation is not None and len(reps) == n else (None, None)
    if built is None or built[5] == _rk.BUILD_CANCELLED:
        built, finished = _rebuild_raw(w.px, w.py, reps), None
    T, H, mm, order, q, status, degenerate = built
    m = len(tris_in)
    if status != _rk.BUILD_OK:
        return None
    tri, rebuilt_keys = finished if finished is not None else _rk.finish(T, H, mm, order, nn)
    if len(tri) != m:
        return None
    tris_in = np.ascontiguousarray(tris_in, dtype=np.int64)
    if degenerate and exact_flags is not None:
        flags = exact_flags()
    # Once this succeeds the flips are abandoned, and their arrays hold the results (fresh ones
    # would cost page faults); until then, a paused flip loop's stack must survive.
    input_keys = w.stack[: 3 * m] if w.sp == 0 else np.empty(3 * m, dtype=np.int64)
    input_keys = input_keys[: _rk.input_edge_keys(tris_in, flags, nn, input_keys)]
    flips = 0
    if degenerate:
        missing = _rk.sorted_difference(np.sort(input_keys), np.sort(rebuilt_keys))
        rank = np.empty(n, dtype=np.int64)
        rank[order] = np.arange(len(order))
        status, flips = _rk.reconcile(T, H, mm, q, rank[missing // nn], rank[missing % nn])
        if status != _rk.BUILD_OK:
            return None
        tri, rebuilt_keys = _rk.finish(T, H, mm, order, nn)
    out = w.T[: 3 * m].reshape(m, 3)
    src = w.H[:m]
    _rk.rebuild_stats(tri, tris_in, flags, out, src)

    def stats():
        total = len(rebuilt_keys)
        na, nb = _rk.shared_candidates(rebuilt_keys, input_keys)
        a, b = np.sort(rebuilt_keys[:na]), np.sort(input_keys[:nb])
        return src, total - int(_rk.count_common(a, b))

    return _Outcome(
        out,
        np.zeros((0, 2), dtype=np.int64),
        np.zeros(0, dtype=np.int64),
        w.flips + int(flips),
        w.exact_fallbacks,
        True,
        stats,
    )


def _insert(w: _Work, order: np.ndarray, constrained: bool, convex_fill: bool, line_set) -> list[int]:
    """Insert the vertices ``order`` one by one; returns the ones left out (outside the domain)."""
    skipped = []
    t = 0
    # Start in a triangle of the domain.
    inside = np.flatnonzero(~w.outside[: w.m])
    if len(inside):
        t = int(inside[0])
    for v in order.tolist():
        max_steps = 4 * w.m + 100
        status, e, w.seed = _rk.walk(w.T, w.H, w.px, w.py, t, w.px[v], w.py[v], w.seed, max_steps)
        if status == 3:
            w.exact_fallbacks += 1
            status, e, w.seed = _walk_py(w, t, v, w.seed, max_steps)
        if status == 4 or (status == 2 and not convex_fill):
            status, e = _locate_brute(w, v)
        if status == 5:
            raise InternalError(f"point {v} coincides with a vertex of the triangulation")
        if status == 2:
            if constrained:
                skipped.append(v)
                continue
            new = _extend_hull(w, e, v)
        elif status == 0:
            tri = e // 3
            if w.outside[tri]:
                skipped.append(v)
                continue
            a, b, c = (int(x) for x in w.T[3 * tri : 3 * tri + 3])
            new = w.replace([tri], [(a, b, v), (b, c, v), (c, a, v)], outside_flags=[False] * 3)
        else:
            tw = int(w.H[e])
            t1 = e // 3
            a, b = int(w.T[e]), int(w.T[_nx_py(e)])
            c = int(w.T[_pv_py(e)])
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
                d = int(w.T[_pv_py(tw)])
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


def _boundary_keys(triangles: np.ndarray, halfedges: np.ndarray, n: int) -> np.ndarray:
    """The boundary half-edges ``a -> b`` (those without a twin) as sorted keys ``a * n + b`` (int64)."""
    flat = triangles.reshape(-1)
    b = np.flatnonzero(halfedges < 0)
    return np.sort(flat[b] * np.int64(n) + flat[np.where(b % 3 == 2, b - 2, b + 1)])


def _check_on_hull(points: np.ndarray, triangles: np.ndarray, hull_keys: np.ndarray, parts: int = 1):
    """The exact self-check of a result on the input's own points and hull; None when unsure.

    Everything that the result could get wrong is recomputed from the arrays
    to be written, independently of how they were made
    (:func:`delcheck._fastcheck.check_arrays`): every triangle strictly
    counter-clockwise, twins paired afresh (each edge used once, or twice in
    opposite directions), and the exact in-circle test on every interior
    edge; then every point used, and the boundary half-edges. What cannot
    have changed is not redone: the points are the input's, bit for bit,
    already found free of NaN and duplicates, and the input's boundary,
    ``hull_keys`` (:func:`_boundary_keys`), was proved to be the convex hull:
    one convex loop winding once through every hull corner. With the same
    boundary half-edges, the triangles cover the hull exactly once (the
    number covering a point is the boundary's winding number around it; see
    :mod:`delcheck.validity`).

    Parameters
    ----------
    points : ndarray of float64, shape (n, 2)
        The input's points (the array it was validated with).
    triangles : ndarray of int, shape (m, 3)
        The result, as it will be written.
    hull_keys : ndarray of int64
        :func:`_boundary_keys` of the validated input.
    parts : int, default 1
        Threads for :func:`delcheck._fastcheck.check_arrays` (the result does
        not depend on it).

    Returns
    -------
    Report or None
        The report :func:`delcheck.check.verify` gives a Delaunay mesh (valid,
        Delaunay, on the hull, with its edge counts); None for anything else
        (a clockwise or flat triangle, a pairing the compiled pass declines,
        an undecided predicate, a failing edge, an unused point, another
        boundary, a small mesh), for :func:`delcheck.check.verify` to decide.
    """
    from .engine import fast_kernels
    from .report import Report

    n, m = len(points), len(triangles)
    fast = fast_kernels(m)
    if fast is None or m == 0:
        return None
    tris = np.ascontiguousarray(triangles, dtype=np.int64)
    if tris.min() < 0 or tris.max() >= n:
        return None
    _, halfedges, signs = fast.check_arrays(points, tris, parts=parts)
    # signs: -1 (not tested, or locally Delaunay), 0 (cocircular), 1 (failing), UNDECIDED (2)
    if halfedges is None or signs.max(initial=-1) > 0:
        return None
    used = np.zeros(n, dtype=bool)
    used[tris.reshape(-1)] = True
    if not used.all() or not np.array_equal(_boundary_keys(tris, halfedges, n), hull_keys):
        return None
    return Report(
        points=n,
        triangles=m,
        mode="delaunay",
        delaunay=True,
        valid=True,
        boundary_is_convex_hull=True,
        interior_edges=(3 * m - len(hull_keys)) // 2,
        cocircular_edges=int(np.count_nonzero(signs == 0)),
    )


def _check_flips(points: np.ndarray, triangles: np.ndarray, halfedges: np.ndarray, reference, hull_keys: np.ndarray):
    """The exact self-check of a result flips alone made from a validated input; None when unsure.

    The same facts as :func:`_check_on_hull`, recomputed where the result
    differs from the input (:func:`delcheck._repair_kernels.check_flipped`):
    every triangle in a slot whose row changed is tested for strict
    counter-clockwise orientation, and every edge with a changed triangle on
    either side gets the exact in-circle test. An edge between two slots
    whose rows are the input's, exactly, is the input's edge between the
    same two triangles (a valid triangulation has one triangle on each side
    of an edge), so the input's exact sign for it stands when it was not
    failing. The twins the flips left are not trusted: each one is verified
    (an involution with reversed endpoints), which with strictly
    counter-clockwise triangles is all the covering argument of
    :func:`_check_on_hull` needs; then every point used, and the boundary
    half-edges equal to the input's proven hull.

    Parameters
    ----------
    points : ndarray of float64, shape (n, 2)
        The input's points (the array it was validated with).
    triangles : ndarray of int64, shape (m, 3)
        The result, as it will be written.
    halfedges : ndarray of int64, shape (3m,)
        The result's twins as the flips left them (verified here).
    reference : tuple of (ndarray of int64, shape (m, 3), ndarray of int8, shape (3m,))
        The validated input triangles (all strictly counter-clockwise) and
        their exact in-circle signs by smaller half-edge.
    hull_keys : ndarray of int64
        :func:`_boundary_keys` of the validated input.

    Returns
    -------
    Report or None
        As :func:`_check_on_hull`; None for anything else (something wrong,
        an undecided predicate, arrays of another shape), for
        :func:`delcheck.check.verify` to decide.
    """
    from .report import Report

    ref_tris, ref_signs = reference
    n, m = len(points), len(triangles)
    if m == 0 or ref_tris.shape != (m, 3) or halfedges.shape != (3 * m,) or ref_signs.shape != (3 * m,):
        return None
    flat = np.ascontiguousarray(triangles, dtype=np.int64).reshape(-1)
    status, boundary, cocircular = _rk.check_flipped(
        np.ascontiguousarray(points),
        flat,
        np.ascontiguousarray(halfedges, dtype=np.int64),
        np.ascontiguousarray(ref_tris, dtype=np.int64).reshape(-1),
        np.ascontiguousarray(ref_signs, dtype=np.int8),
        np.zeros(n, dtype=np.uint8),
        np.empty(m, dtype=np.uint8),
    )
    if status != _rk.CHECK_OK or boundary != len(hull_keys):
        return None
    if not np.array_equal(_boundary_keys(flat, halfedges, n), hull_keys):
        return None
    return Report(
        points=n,
        triangles=m,
        mode="delaunay",
        delaunay=True,
        valid=True,
        boundary_is_convex_hull=True,
        interior_edges=(3 * m - boundary) // 2,
        cocircular_edges=int(cocircular),
    )


def _self_check(
    result: RepairResult, merge_duplicates: bool, expected_unused, hull_keys=None, parts: int = 1, flipped=None
) -> None:
    """Re-verify the result exactly; raise InternalError rather than return a wrong one.

    ``hull_keys``: the input's boundary half-edges when the input covered
    its convex hull (default mode, no merged vertices): then
    :func:`_check_flips` (given ``flipped``, its ``(halfedges, reference)``,
    when flips alone made the result) or else :func:`_check_on_hull` may
    accept the result, and otherwise (or when it is unsure)
    :func:`delcheck.check.verify` decides. ``parts``: threads for
    :func:`_check_on_hull`.
    """
    from .check import verify

    if hull_keys is not None and result.mode == "delaunay":
        t = time.perf_counter()
        if flipped is not None:
            report = _check_flips(result.points, result.triangles, flipped[0], flipped[1], hull_keys)
        else:
            report = _check_on_hull(result.points, result.triangles, hull_keys, parts)
        if report is not None:
            report.seconds = time.perf_counter() - t
            result.check = report
            return
    report = verify(
        result.points,
        result.triangles,
        result.lines if len(result.lines) else None,
        mode=result.mode,
        merge_duplicates=merge_duplicates,
    )
    result.check = report
    if not report.valid:
        errs = [f"{f.code}: {f.message}" for f in report.findings if f.severity == ERROR]
        raise InternalError("repair produced an invalid triangulation: " + "; ".join(errs))
    if any(f.code == "reoriented_triangles" for f in report.findings):  # the result is counter-clockwise
        raise InternalError("repair produced clockwise triangles")
    if result.mode == "delaunay":
        if not report.delaunay:
            raise InternalError(
                f"repair result is not Delaunay ({len(report.non_delaunay_edges)} non-Delaunay edges, "
                f"{len(report.unused_points)} unused points, convex hull boundary: "
                f"{report.boundary_is_convex_hull})"
            )
        return
    problems = []
    if report.non_delaunay_edges:
        problems.append(f"{len(report.non_delaunay_edges)} non-Delaunay unconstrained edges")
    if report.missing_constraints:
        problems.append(f"{len(report.missing_constraints)} constraints missing")
    if expected_unused is not None and sorted(report.unused_points) != sorted(int(v) for v in expected_unused):
        problems.append("points inside the domain were left unused")
    if problems:
        raise InternalError("repair result is not constrained Delaunay: " + ", ".join(problems))


def warm_up() -> None:
    """Load (or compile) the kernels of a large flips-only repair, on a tiny mesh.

    :func:`delcheck.engine.preload` runs this in a background thread while
    the input is checked. It takes the same steps as :func:`_repair_in_place`
    and :func:`_self_check` on that path, so the arguments have the types of
    the real calls and those find the loaded code.
    """
    points = np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [1.0, 1.0]])
    tris = np.array([[0, 1, 2], [1, 3, 2]], dtype=np.int64)
    halfedges = np.array([-1, 5, -1, -1, -1, 1], dtype=np.int64)
    signs = np.array([-1, 1, -1, -1, -1, -1], dtype=np.int8)  # edge 1-2 fails: one flip
    w = _Work(points, tris.copy(), halfedges.copy(), len(tris), adopt=True)
    _rk.edge_flags(halfedges, signs)
    w.push_failing(signs)
    w.start_tracking()
    w.split_first_pass(threaded=False)
    w.lawson(limit=10)
    w.lawson()
    _flip_stats(w, tris, len(points))
    _check_flips(points, w.T[:6].reshape(-1, 3), w.H[:6], (tris, signs), _boundary_keys(tris, halfedges, 4))


def _carry_cell_data(data: dict, source: np.ndarray) -> dict:
    """Cell data for the output triangles: kept where a triangle is unchanged.

    A new or changed triangle has no input triangle to take data from: floats
    get NaN, signed integers -1, unsigned integers and booleans 0.
    """
    carried = {}
    kept = source >= 0
    for name, values in data.items():
        values = np.asarray(values)
        if values.dtype.kind == "f":
            fill = np.nan
        elif values.dtype.kind == "i":
            fill = -1
        else:
            fill = 0
        out = np.full((len(source),) + values.shape[1:], fill, dtype=values.dtype)
        out[kept] = values[source[kept]]
        carried[name] = out
    return carried


def _line_sources(lines_in: np.ndarray, lines_out: np.ndarray, vertex_map: np.ndarray | None) -> np.ndarray:
    """For each output segment, the input segment it is or is a piece of (-1: none found).

    An output segment with the endpoints of an input segment is that segment.
    The others are pieces of an input segment split where a point was inserted
    on it: from one end of a segment missing from the output, the pieces are
    followed through inserted points (which no input segment ends at) to the
    other end. Vertices only: no coordinate is looked at.
    """
    source = np.full(len(lines_out), -1, dtype=np.int64)
    if not len(lines_in) or not len(lines_out):
        return source
    vm = np.arange(int(max(lines_in.max(), lines_out.max())) + 1) if vertex_map is None else vertex_map
    first: dict[tuple[int, int], int] = {}
    for i, (u, v) in enumerate(zip(vm[lines_in[:, 0]].tolist(), vm[lines_in[:, 1]].tolist())):
        first.setdefault((min(u, v), max(u, v)), i)
    out_index = {(min(u, v), max(u, v)): j for j, (u, v) in enumerate(lines_out.tolist())}
    ends = {v for key in first for v in key}
    pieces: dict[int, list[int]] = {}
    for key, j in out_index.items():
        if key in first:
            source[j] = first[key]
        else:
            for v in key:
                pieces.setdefault(v, []).append(j)
    for (p, q), i in first.items():
        if (p, q) in out_index:
            continue
        for j in pieces.get(p, []):
            path, at = [j], p
            while True:
                u, v = lines_out[path[-1]].tolist()
                at = v if u == at else u
                if at in ends or len(pieces.get(at, [])) != 2:
                    break
                path.append(next(k for k in pieces[at] if k != path[-1]))
            if at == q and all(source[k] < 0 for k in path):
                source[path] = i
                break
    return source


_GMSH_TAGS = ("gmsh:physical", "gmsh:geometrical")


def _gmsh_tags_for_new_triangles(carried: dict, data: dict, source: np.ndarray) -> dict:
    """Gmsh's physical and geometrical tags of new triangles: the input's most common tag
    (the triangles fill the same region), not the -1 of :func:`_carry_cell_data`, which is no
    Gmsh entity and which meshio's Gmsh 4.1 writer would take as the block's entity."""
    new = source < 0
    for key in _GMSH_TAGS:
        values = np.asarray(data.get(key, ()))
        if key not in carried or values.ndim != 1 or values.dtype.kind not in "iu" or not new.any():
            continue
        good = values[values >= 0]
        if len(good):
            unique, counts = np.unique(good, return_counts=True)
            carried[key][new] = unique[np.argmax(counts)]
    return carried


def _gmsh_major_version(path) -> int | None:
    """The major version in a gmsh file's ``$MeshFormat`` header, if it has one."""
    try:
        with open(path, "rb") as f:
            head = f.read(256).split()
        return int(float(head[head.index(b"$MeshFormat") + 1]))
    except (OSError, ValueError, IndexError):
        return None


def repair_file(
    path,
    out=None,
    *,
    mode: str = "delaunay",
    rebuild: bool = False,
    merge_duplicates: bool = False,
    input_format: str | None = None,
    output_format: str | None = None,
) -> dict:
    """Read a mesh, :func:`repair` it, and write the result (``delcheck repair``).

    Every vertex is written in its original order with its stored coordinates
    (z included) and point data. Output triangles that are input triangles
    keep their cell data; see :func:`_carry_cell_data` for the others (Gmsh's
    ``gmsh:physical`` and ``gmsh:geometrical`` tags: the input's most common). Line
    cells are written back (in constrained mode, split where an inserted
    point fell on one) where the output format stores them.

    Parameters
    ----------
    path : str or os.PathLike
    out : str or os.PathLike, optional
        Where to write; nothing is written when None (a dry run). The file is
        written atomically, and only after the result passed the exact check;
        a file written by meshio is read back before it replaces ``out`` and
        must hold the repaired points and triangles (else InternalError, and
        nothing is written).
    mode, rebuild, merge_duplicates
        As for :func:`repair`.
    input_format, output_format : str, optional
        meshio format names, instead of guessing from the extensions.

    Returns
    -------
    dict
        The repair statistics (:meth:`RepairResult.to_dict`) with ``file``,
        ``points``, ``input_triangles``, ``projection``, ``delaunay`` (of the
        output, in ``mode``) and the input's non-error ``findings``.

    Raises
    ------
    ReadError, WriteError, InvalidMeshError, InternalError
    """
    from .errors import WriteError
    from .io import project_to_plane, read_mesh, write_mesh

    data = read_mesh(path, file_format=input_format)
    projection = project_to_plane(data.points)

    def write(result, commit=True):
        file_format = output_format
        if (
            output_format is None
            and data.file_format == "gmsh"
            and str(out).lower().endswith(".msh")
            and _gmsh_major_version(path) == 2
        ):
            file_format = "gmsh22"  # keep the input's variant: meshio's 4.1 writer drops gmsh:physical
        lines = result.lines if mode == "constrained" else data.lines
        carried = _carry_cell_data(data.triangle_data, result.source_triangles)
        carried = _gmsh_tags_for_new_triangles(carried, data.triangle_data, result.source_triangles)
        line_data = (
            data.line_data
            if mode != "constrained"
            else _carry_cell_data(data.line_data, _line_sources(data.lines, result.lines, result.vertex_map))
            if data.line_data
            else {}
        )
        return write_mesh(
            out,
            data.points,
            result.triangles,
            point_data=data.point_data,
            triangle_data=carried,
            file_format=file_format,
            lines=lines,
            commit=commit,
            line_data=line_data,
        )

    # Written under a temporary name while the self-check runs (io's staged write), renamed
    # over ``out`` once it passed. A write that fails is reported only then, as if written after.
    staged, failed = [], []

    def write_staged(result):
        try:
            staged.append(write(result, commit=False))
        except WriteError as exc:
            failed.append(exc)

    try:
        result = _repair(
            projection.xy,
            data.triangles,
            data.lines if mode == "constrained" else None,
            mode=mode,
            rebuild=rebuild,
            merge_duplicates=merge_duplicates,
            meanwhile=None if out is None else write_staged,
        )
        if failed:
            raise failed[0]
        if staged:
            staged[0].commit()
    finally:
        for handle in staged:
            handle.discard()
    report = result.check
    # repair() raised InternalError had the result not passed; in constrained mode
    # unused points outside the domain are allowed (they cannot be inserted).
    delaunay = bool(
        report.valid
        and not report.non_delaunay_edges
        and not report.missing_constraints
        and (mode == "constrained" or report.delaunay)
    )
    return {
        "file": str(path),
        "points": int(len(data.points)),
        "input_triangles": int(len(data.triangles)),
        "projection": projection.kind,
        **result.to_dict(),
        "delaunay": delaunay,
        "findings": [f.to_dict() for f in result.findings],
    }
