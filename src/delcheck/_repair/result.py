"""What a repair returns (:class:`RepairResult`), and the typed results its steps hand each other."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np

from ..engine import engine as current_engine
from ..findings import Finding
from ..report import Report

MODES = ("delaunay", "constrained")


@dataclass
class RepairResult:
    """The outcome of :func:`delcheck.repair`.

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
        into its own slots (see :mod:`delcheck._repair`) has few or none: only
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
        The self-check's report on the result (see :mod:`delcheck._repair.selfcheck`).
    timings : dict
        Seconds per phase: ``validate``, ``repair`` (filling, flips,
        insertion, or the rebuild), ``stats``, ``self_check``, and ``write``
        from :func:`delcheck.repair_file` (which may overlap the self-check).
    exact_fallbacks : int
        Steps the compiled kernels could not decide (coordinates spanning
        extreme exponent ranges) and that were decided in Python instead:
        in-circle tests, point walks, or the whole sweep.
    engine : str
        The engine that made it (:func:`delcheck.engine.engine`).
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
    findings: list[Finding] = field(default_factory=list)
    check: Report | None = None
    timings: dict[str, float] = field(default_factory=dict)
    exact_fallbacks: int = 0
    engine: str = field(default_factory=current_engine)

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
            "engine": self.engine,
        }


class Stats(NamedTuple):
    """``source_triangles`` and ``edges_changed`` of a result (see :class:`RepairResult`)."""

    source_triangles: np.ndarray
    edges_changed: int


class FlipReference(NamedTuple):
    """What :func:`delcheck._repair.selfcheck.check_flips` needs of a result that flips alone made."""

    halfedges: np.ndarray  # the result's twins as the flips left them (not trusted: verified)
    triangles: np.ndarray  # the validated input triangles, all strictly counter-clockwise
    signs: np.ndarray  # their exact in-circle signs by smaller half-edge


@dataclass
class InPlace:
    """A repair of the input's own connectivity (:func:`delcheck._repair.inplace.repair_in_place`).

    ``stats`` computes the :class:`Stats` when called (it may run beside the
    self-check); ``all_used``: the result uses exactly the input's vertices
    (nothing was inserted); ``flipped`` is set when flips alone made
    ``triangles`` from the validated input.
    """

    triangles: np.ndarray
    lines: np.ndarray
    expected_unused: np.ndarray
    flips: int
    exact_fallbacks: int
    all_used: bool
    stats: Callable[[], Stats]
    flipped: FlipReference | None = None


class RebuildInstead(Exception):
    """The input cannot be repaired in place (its boundary, its components): build from the points.

    Not an error the caller sees: :func:`delcheck.repair` catches it and
    rebuilds, with ``reason`` as :attr:`RepairResult.rebuild_reason`.
    """

    def __init__(self, reason: str):
        super().__init__(reason)
        self.reason = reason
