"""The working triangulation of a repair: flat, growable arrays, and the flip loop over them."""

from __future__ import annotations

import threading

import numpy as np

from ..mesh import next_halfedge, prev_halfedge
from ..predicates import incircle, orient2d_scalar
from .kernels import kernels


class Work:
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
        self.rk = kernels()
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
        self.made = np.zeros(3 * cap, dtype=np.uint8)  # 1: made by a flip (see the kernels' _flip)
        self.outside = np.zeros(cap, dtype=bool)
        self.stack = np.empty(3 * cap, dtype=np.int64)
        self.instack = np.zeros(3 * cap, dtype=np.uint8)
        self.ctl = np.zeros(self.rk.CTL_SIZE, dtype=np.int64)
        self.ctl[self.rk.LIMIT] = -1
        self.m = m
        self.exact_fallbacks = 0
        self._xy_lists: tuple[list[float], list[float]] | None = None
        self.seed = 12345
        self.pend_e = np.empty(self.PENDING, dtype=np.int64)
        self.pend_quad = np.empty((self.PENDING, 4), dtype=np.int64)
        self.signs = np.zeros(1, dtype=np.int8)
        self.removed = np.zeros(1, dtype=np.int64)
        self.tracking = False
        self.edges: int | None = None  # the number of edges, when known without H
        self._resolved = (np.zeros(0, dtype=np.int64), np.zeros((0, 4), dtype=np.int64), np.zeros(0, dtype=np.int8))
        self._regions: bool | None = None  # see split_first_pass

    @property
    def sp(self) -> int:
        return int(self.ctl[self.rk.SP])

    @sp.setter
    def sp(self, value: int) -> None:
        self.ctl[self.rk.SP] = value

    @property
    def flips(self) -> int:
        return int(self.ctl[self.rk.FLIPS])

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
        self.sp = self.rk._push(self.stack, self.sp, self.instack, self.H, self.fixed, e)

    def push_all(self) -> None:
        """Queue every interior, non-fixed edge once (ascending half-edge id), at the next :meth:`lawson`."""
        self.ctl[self.rk.SEED] = self.rk.SEED_ALL

    def push_failing(self, signs: np.ndarray) -> None:
        """Queue, at the next :meth:`lawson`, only the edges whose in-circle sign is 1 or undecided.

        ``signs``: the check's signs per smaller half-edge of the current
        triangles (:attr:`delcheck.validity.Validation.halfedge_signs`). The
        other edges are locally Delaunay already, which is all the loop
        needs to know about an edge that is not queued.
        """
        self.signs = np.ascontiguousarray(signs, dtype=np.int8)
        self.ctl[self.rk.SEED] = self.rk.SEED_SIGNS

    def start_tracking(self) -> None:
        """Record the input edges flips remove, for :func:`delcheck._repair.stats.flip_stats` (after flips only).

        Every current edge must be an input edge (``made`` all 0: nothing but
        flips has changed the triangles).
        """
        self.removed = np.empty(2 * self.m + 16, dtype=np.int64)  # at most one entry per input edge
        self.ctl[self.rk.TRACK] = 1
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
                self.rk.lawson_region(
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
        ctl[self.rk.FLIPS] += sum(int(out[0]) for out in outs)
        nrem = int(ctl[self.rk.NREMOVED])
        for k in range(parts):
            got = int(outs[k][2])
            self.removed[nrem : nrem + got] = removed[k][:got]
            nrem += got
        ctl[self.rk.NREMOVED] = nrem
        self.rk.seed_deferred(
            self.stack,
            self.instack,
            ctl,
            deferred,
            np.array([[3 * cuts[k], outs[k][1]] for k in range(parts)], dtype=np.int64),
        )
        if any(int(out[3]) == self.rk.OVER_LIMIT for out in outs):
            ctl[self.rk.STATUS] = self.rk.OVER_LIMIT
            return False
        return True

    def lawson(self, limit: int = -1) -> bool:
        """Run the compiled flip loop until the stack is empty, deciding sentinels exactly.

        With ``limit`` >= 0, stop early when more flips than that are done or
        foreseen (see :func:`delcheck._repair_kernels.lawson`) and return
        False; calling again (without a limit) goes on where it stopped.
        """
        ctl = self.ctl
        ctl[self.rk.LIMIT] = limit
        if self._regions is not None and ctl[self.rk.SEED] == self.rk.SEED_SIGNS:
            if not self._first_pass_in_regions(limit):
                return False
        res_e, res_quad, res_sign = self._resolved
        while True:
            ctl[self.rk.M3] = 3 * self.m
            npend = int(
                self.rk.lawson(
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
            if ctl[self.rk.STATUS] == self.rk.OVER_LIMIT:
                self._resolved = (res_e, res_quad, res_sign)
                return False
            if npend == 0 and self.sp == 0:
                self._resolved = (res_e, res_quad, res_sign)
                return True

    # -- topology helpers (Python level) -----------------------------------
    def succ(self, e: int) -> int:
        """The boundary half-edge leaving the end of boundary half-edge ``e``."""
        H = self.H
        f = next_halfedge(e)
        while H[f] >= 0:
            f = next_halfedge(int(H[f]))
        return f

    def pred(self, e: int) -> int:
        """The boundary half-edge entering the start of boundary half-edge ``e``."""
        H = self.H
        g = prev_halfedge(e)
        while H[g] >= 0:
            g = prev_halfedge(int(H[g]))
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
                outer[(int(T[e]), int(T[next_halfedge(e)]))] = (tw, int(fixed[e]))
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
