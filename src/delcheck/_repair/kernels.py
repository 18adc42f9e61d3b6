"""Repair's kernels, and the typed results of the ones that return tuples.

Every kernel repair calls is in :mod:`delcheck._core` on the compiled engine,
and in :mod:`delcheck._repair_kernels` otherwise, statement for statement the
same (tests/test_core_repair.py compares them array for array).
:func:`kernels` picks one at each call, so the engine can change between calls.
"""

from __future__ import annotations

from types import ModuleType
from typing import NamedTuple

import numpy as np

from ..engine import core

# The statuses of the ``walk`` kernel (and of its exact Python twin, steps.walk_exact).
WALK_INSIDE = 0  # inside the triangle of the half-edge
WALK_ON_EDGE = 1  # on the interior of the half-edge
WALK_OUTSIDE = 2  # right of the boundary half-edge
WALK_UNDECIDED = 3  # an orientation the kernel could not decide
WALK_LOST = 4  # the step limit was hit
WALK_ON_VERTEX = 5  # on a vertex of the triangle

# What the ``sweep`` kernel returns instead of a triangle count.
SWEEP_UNDECIDED = -1
SWEEP_COLLINEAR = -2


def kernels() -> ModuleType:
    """The module serving repair's kernels: :mod:`delcheck._core` on the compiled engine, else
    :mod:`delcheck._repair_kernels` (the same names and constants)."""
    compiled = core()
    if compiled is not None:
        return compiled
    from .. import _repair_kernels

    return _repair_kernels


class RawBuild(NamedTuple):
    """The raw result of the ``rebuild`` kernel (incremental insertion), before ``finish``.

    ``order`` maps the build's vertex ids (insertion ranks) to the original
    ones, ``coords`` holds their coordinates; ``triangles`` / ``halfedges``
    are flat, ``triangle_count`` triangles long, ghosts included. ``status`` is one of
    the ``BUILD_*`` constants; ``degenerate``: four cocircular points were met
    (the Delaunay triangulation is then not unique).
    """

    triangles: np.ndarray
    halfedges: np.ndarray
    triangle_count: int
    order: np.ndarray
    coords: np.ndarray
    status: int
    degenerate: bool


def rebuild_raw(px: np.ndarray, py: np.ndarray, ids: np.ndarray, cancel: np.ndarray | None = None) -> RawBuild:
    """The ``rebuild`` kernel on the points ``ids``, with int32 triangle arrays when they fit.

    ``cancel``: a one-element int64 array; setting it to 1 makes the build
    stop (status ``BUILD_CANCELLED``).
    """
    ids = np.ascontiguousarray(ids, dtype=np.int64)
    index = np.zeros(0, dtype=np.int32 if 6 * len(ids) + 64 < 2**31 else np.int64)
    stop = np.zeros(1, dtype=np.int64) if cancel is None else cancel
    T, H, m, order, q, status, degenerate = kernels().rebuild(px, py, ids, stop, index)
    return RawBuild(T, H, int(m), order, q, int(status), bool(degenerate))


def finish(build: RawBuild, n: int) -> tuple[np.ndarray, np.ndarray]:
    """``(triangles, edge_keys)`` of a finished build, in the original vertex ids (see the ``finish`` kernel)."""
    return kernels().finish(build.triangles, build.halfedges, build.triangle_count, build.order, np.int64(max(n, 1)))
