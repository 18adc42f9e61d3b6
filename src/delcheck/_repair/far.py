"""Is a large input far from Delaunay? Then its rebuild is started early, in a second thread.

A large mesh that needs only flips but is far from Delaunay is rebuilt from
its points instead (:func:`delcheck._repair.rebuild.place_rebuilt`). Two
deterministic hints decide it early, so that the result depends on the input
alone: many very obtuse triangles in a sample (:func:`looks_far`), then many
failing edges in the same sample (:func:`sample_failing`); and, while the
flips run, more flips foreseen than :data:`FAR_FLIPS_PER_VERTEX` per vertex.
The size from which any of this is tried is the engine policy's
:data:`delcheck.engine.REPAIR_LARGE_TRIANGLES`.
"""

from __future__ import annotations

import threading

import numpy as np

from ..mesh import next_halfedge, prev_halfedge
from ..predicates import incircle
from .kernels import RawBuild, finish, kernels, rebuild_raw

# The flip budget per vertex before the flips give way to the rebuild.
FAR_FLIPS_PER_VERTEX = 2.5
# Rebuild at once, without trying flips first, when more than FAR_OBTUSE_FRACTION
# of a sample of the input triangles has an angle above 150 degrees and at least
# FAR_FAILING_FRACTION of the interior edges fail the in-circle test. (Delaunay
# triangulations of real point sets have few such triangles; an x-sorted sweep
# of the same points has nearly nothing else.)
FAR_OBTUSE_FRACTION = 0.25
FAR_FAILING_FRACTION = 0.10
FAR_SAMPLE = 4096


def _sample(m: int) -> np.ndarray:
    """The triangles both hints look at: :data:`FAR_SAMPLE` evenly spaced slots (deterministic)."""
    return np.linspace(0, m - 1, min(FAR_SAMPLE, m)).astype(np.int64)


def sample_failing(points: np.ndarray, triangles: np.ndarray, halfedges: np.ndarray) -> float:
    """The fraction of the interior edges of a sample of the triangles that fail the exact in-circle test.

    The sample is :func:`looks_far`'s; each interior edge of a sampled
    triangle counts once per sampled triangle it bounds.
    """
    t = _sample(len(triangles))
    e = (3 * t[:, None] + np.arange(3)).reshape(-1)
    tw = halfedges[e]
    e, tw = e[tw >= 0], tw[tw >= 0]
    if not len(e):
        return 0.0
    flat = triangles.reshape(-1)
    a, b = flat[e], flat[next_halfedge(e)]
    c = flat[prev_halfedge(e)]  # the third vertex of e's triangle
    d = flat[prev_halfedge(tw)]  # the third vertex of the twin's
    failing = incircle(points[a], points[b], points[c], points[d]) > 0
    return float(np.count_nonzero(failing)) / len(e)


def looks_far(points: np.ndarray, triangles: np.ndarray) -> bool:
    """Does a sample of the triangles have many angles above 150 degrees? (A deterministic hint.)"""
    t = triangles[_sample(len(triangles))]
    if not len(t) or t.min() < 0 or t.max() >= len(points):
        return False  # invalid: validation will say so
    with np.errstate(all="ignore"):
        a, b, c = points[t[:, 0]], points[t[:, 1]], points[t[:, 2]]
        sq = np.sort(np.stack([((b - c) ** 2).sum(1), ((c - a) ** 2).sum(1), ((a - b) ** 2).sum(1)], 1), 1)
        # the angle opposite the longest side is above 150 degrees: its cosine is below -cos(30)
        obtuse = sq[:, 0] + sq[:, 1] - sq[:, 2] < -np.sqrt(3.0) * np.sqrt(sq[:, 0] * sq[:, 1])
    return bool(np.count_nonzero(obtuse) > FAR_OBTUSE_FRACTION * len(t))


class Speculation:
    """The Delaunay triangulation of all the points, built in a second thread meanwhile.

    Started before the input is validated, on large inputs that look far
    from Delaunay (:func:`looks_far`) when a second core is idle
    (:func:`delcheck._repair.cpu.second_core_idle`), so that the rebuild is
    ready (or nearly) when the validation is. When it is not needed after
    all, :meth:`stop` cancels it (the build checks a flag every 4096 points).
    It is used only when the input has no duplicate points (it triangulates
    them all), and only where the same rebuild would be computed anyway: it
    changes the time taken, never the result. A finished build is also
    turned into triangles (the ``finish`` kernel) there.
    """

    def __init__(self, points: np.ndarray):
        n = len(points)
        self.cancel = np.zeros(1, dtype=np.int64)
        px = np.ascontiguousarray(points[:, 0], dtype=np.float64)
        py = np.ascontiguousarray(points[:, 1], dtype=np.float64)
        self._out: RawBuild | None = None
        self._finished: tuple[np.ndarray, np.ndarray] | None = None

        def run() -> None:
            try:
                self._out = rebuild_raw(px, py, np.arange(n, dtype=np.int64), self.cancel)
                if self._out.status == kernels().BUILD_OK:
                    self._finished = finish(self._out, n)
            except BaseException:  # noqa: BLE001 - a failed speculation is simply not used
                self._out = self._finished = None

        self._thread = threading.Thread(target=run, name="delcheck-rebuild", daemon=True)
        self._thread.start()

    def result(self) -> tuple[RawBuild | None, tuple[np.ndarray, np.ndarray] | None]:
        """``(build, finished)``: as from :func:`~delcheck._repair.kernels.rebuild_raw` (or None), and its
        :func:`~delcheck._repair.kernels.finish` (or None)."""
        self._thread.join()
        return self._out, self._finished

    def stop(self) -> None:
        self.cancel[0] = 1
        self._thread.join()
