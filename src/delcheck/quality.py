"""Triangle quality: angles, radius-edge ratios, and the gates of ``--min-angle`` and ``--max-radius-edge-ratio``.

Delaunay triangulations maximise the minimum angle, and mesh generators
(Triangle's ``-q``) bound it; these gates check such a bound.

The verdict of a gate is exact. A triangle has an angle below ``t`` (at most
90 degrees) exactly when, at one of its corners, the dot product ``d`` of the
two edge vectors is positive and ``d**2 > cos(t)**2 * |u|**2 * |v|**2``;
:func:`delcheck.predicates.angle_below` decides that exactly for a rational
``cos(t)**2``. The radius-edge ratio of a triangle is ``1 / (2 sin(a))`` with
``a`` its smallest angle (law of sines), so ``R / l_min > r`` exactly when an
angle has a squared cosine above ``1 - 1 / (4 r**2)``: a rational number for
every float ``r``, and that gate is exact without qualification.

``cos(t)**2`` of an angle in degrees is irrational but for 30, 45 and 60
degrees (3/4, 1/2, 1/4, used exactly). For any other ``t`` the comparison is
exact against a rational within a few units in the last place of the true
value (``1 - sin(t)**2`` below 45 degrees, ``cos(t)**2`` above, each
rounded to float64); :func:`min_angle_threshold` returns the bound on the
angle this implies (below 5e-14 degrees for every t), and the report carries
it as ``threshold_error_deg``.

The summary figures (angles in degrees, ratios, the histogram) are float
measurements for people; only the gates decide anything.

>>> import numpy as np
>>> pts = np.array([[0.0, 0.0], [1.0, 0.0], [0.5, 0.1], [0.5, 1.0]])
>>> q = assess(pts, np.array([[0, 1, 2], [0, 2, 3]]), min_angle_deg=20)
>>> q.passed, q.failing_count, [t["triangle"] for t in q.failing]
(False, 1, [0])
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from fractions import Fraction
from typing import Any

import numpy as np

from .errors import UsageError
from .predicates import angle_below

__all__ = ["Quality", "assess", "combine", "min_angle_threshold", "radius_edge_threshold", "HISTOGRAM_EDGES_DEG"]

# Bins of the minimum-angle histogram (no triangle has a minimum angle above 60).
HISTOGRAM_EDGES_DEG = (0, 10, 20, 30, 40, 50, 60)
# The triangles a report names: the worst ones, at most this many.
WORST_NAMED = 10
# Angles whose squared cosine is rational, used exactly.
_EXACT_COS2 = {30.0: Fraction(3, 4), 45.0: Fraction(1, 2), 60.0: Fraction(1, 4)}
_EPS = 2.0**-53


def min_angle_threshold(min_angle_deg: float) -> tuple[Fraction, float]:
    """The squared cosine a ``--min-angle`` gate compares with, and its error bound.

    Parameters
    ----------
    min_angle_deg : float
        In (0, 60].

    Returns
    -------
    cos2 : Fraction
        ``cos(t)**2``: exact for 30, 45 and 60 degrees; else ``1 - s`` with
        ``s`` the float64 value of ``sin(t)**2`` below 45 degrees, and the
        float64 value of ``cos(t)**2`` from 45 up.
    error_deg : float
        A bound on how far the angle whose squared cosine is ``cos2`` lies
        from ``t`` (0.0 when exact): 8 units of rounding of the value
        computed, divided by its derivative ``sin(2t)``; below 5e-14
        degrees for every ``t``.

    >>> min_angle_threshold(60)
    (Fraction(1, 4), 0.0)
    >>> cos2, err = min_angle_threshold(20); err < 1e-13
    True
    """
    t = float(min_angle_deg)
    if not 0 < t <= 60:
        raise UsageError("min_angle_deg must lie in (0, 60]")
    if t in _EXACT_COS2:
        return _EXACT_COS2[t], 0.0
    radians = math.radians(t)
    # radians(), sin() or cos() (within an ulp in glibc) and the square each
    # round: 8 eps of the squared value bounds them, and dt = d(value) / sin(2t).
    # Below 45 degrees sin(t)**2 is the smaller, so the better-known, number:
    # cos2 = 1 - sin2 exactly, a rational too.
    if t < 45:
        sin2 = math.sin(radians) ** 2
        cos2, rounded = 1 - Fraction(sin2), sin2
    else:
        cos2 = Fraction(math.cos(radians) ** 2)
        rounded = float(cos2)
    error_rad = 8 * _EPS * rounded / math.sin(2 * radians) + 2 * _EPS * radians
    return cos2, math.degrees(error_rad)


def radius_edge_threshold(max_ratio: float) -> Fraction:
    """The squared cosine of the smallest angle a radius-edge ratio bound allows: ``1 - 1/(4 r**2)``, exact.

    >>> radius_edge_threshold(1.0)
    Fraction(3, 4)
    """
    r = Fraction(max_ratio)
    if not r > Fraction(1, 2):
        raise UsageError("max_ratio must be above 0.5")
    return 1 - 1 / (4 * r * r)


@dataclass
class Quality:
    """Angle and radius-edge quality of a triangulation, and the verdict of its gates.

    Attributes
    ----------
    min_angle_deg, max_angle_deg : float
        The smallest and largest angle of any triangle, in degrees.
    max_radius_edge_ratio : float
        The worst circumradius / shortest edge of any triangle.
    histogram : list of int
        Triangles per bin of minimum angle, the bins of ``HISTOGRAM_EDGES_DEG``.
    worst : list of dict
        The triangles with the smallest minimum angles (at most ``WORST_NAMED``).
    min_angle_gate_deg, max_radius_edge_ratio_gate : float or None
        The gates, when given.
    threshold_error_deg : float
        How far the ``--min-angle`` gate's threshold may be from the angle
        given (see :func:`min_angle_threshold`); 0.0 when exact.
    failing_count : int
        Triangles that violate a gate (exact).
    failing : list of dict
        The worst of them (at most ``WORST_NAMED``), by minimum angle.
    failing_ids : ndarray of int64
        Every triangle that violates a gate (not in the JSON; for plots).
    """

    min_angle_deg: float = 0.0
    max_angle_deg: float = 0.0
    max_radius_edge_ratio: float = 0.0
    histogram: list[int] = field(default_factory=list)
    worst: list[dict[str, Any]] = field(default_factory=list)
    min_angle_gate_deg: float | None = None
    max_radius_edge_ratio_gate: float | None = None
    threshold_error_deg: float = 0.0
    failing_count: int = 0
    failing: list[dict[str, Any]] = field(default_factory=list)
    failing_ids: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=np.int64))

    @property
    def passed(self) -> bool:
        """No triangle violates a gate (True when no gate was given)."""
        return self.failing_count == 0

    def to_dict(self) -> dict[str, Any]:
        """The ``quality`` object of the JSON report."""
        return {
            "min_angle_deg": self.min_angle_deg,
            "max_angle_deg": self.max_angle_deg,
            "max_radius_edge_ratio": self.max_radius_edge_ratio,
            "min_angle_histogram": {"edges_deg": list(HISTOGRAM_EDGES_DEG), "counts": self.histogram},
            "worst_triangles": self.worst,
            "gates": {
                "min_angle_deg": self.min_angle_gate_deg,
                "max_radius_edge_ratio": self.max_radius_edge_ratio_gate,
                "threshold_error_deg": self.threshold_error_deg,
                "passed": self.passed,
                "failing_triangles": self.failing_count,
                "worst_failing": self.failing,
            },
        }


def triangle_angles_deg(points: np.ndarray, triangles: np.ndarray) -> np.ndarray:
    """The three angles of each triangle in degrees (float), at its vertices in row order.

    ``atan2(|cross|, dot)`` is accurate for small and large angles alike;
    coordinates beyond 2**1000 are scaled down by a power of two first (angles
    do not change).
    """
    points = np.asarray(points, dtype=np.float64)
    if len(points) and np.abs(points).max() > 2.0**1000:
        points = points * 2.0**-64
    corners = points[triangles]  # (m, 3, 2)
    u = np.roll(corners, -1, axis=1) - corners
    v = np.roll(corners, 1, axis=1) - corners
    cross = np.abs(u[..., 0] * v[..., 1] - u[..., 1] * v[..., 0])
    dot = u[..., 0] * v[..., 0] + u[..., 1] * v[..., 1]
    return np.degrees(np.arctan2(cross, dot))


def _below(points: np.ndarray, triangles: np.ndarray, cos2: Fraction) -> np.ndarray:
    """Triangles with an angle whose squared cosine exceeds ``cos2`` (an acute one): exact."""
    below = np.zeros(len(triangles), dtype=bool)
    for k in range(3):
        apex, b, c = (points[triangles[:, (k + j) % 3]] for j in range(3))
        below |= angle_below(apex, b, c, cos2)
    return below


def _named(points, triangles, ids, min_angles, ratios) -> list[dict[str, Any]]:
    order = ids[np.lexsort((ids, min_angles[ids]))][:WORST_NAMED]
    centroids = points[triangles[order]].mean(axis=1)
    return [
        {
            "triangle": int(t),
            "vertices": triangles[t].tolist(),
            "min_angle_deg": float(min_angles[t]),
            "radius_edge_ratio": float(ratios[t]),
            "location": c,
        }
        for t, c in zip(order.tolist(), centroids.tolist())
    ]


def assess(
    points, triangles, *, min_angle_deg: float | None = None, max_radius_edge_ratio: float | None = None
) -> Quality:
    """Measure the angles of a valid triangulation and apply the quality gates exactly.

    Parameters
    ----------
    points : array_like of float64, shape (n, 2)
    triangles : array_like of int, shape (m, 3)
        A valid triangulation (see :func:`delcheck.validity.validate`),
        either orientation; ids are reported as given.
    min_angle_deg : float, optional
        Gate: every angle at least this, in (0, 60] degrees.
    max_radius_edge_ratio : float, optional
        Gate: every circumradius / shortest edge at most this (above 0.5;
        an equilateral triangle has 1/sqrt(3)).

    Returns
    -------
    Quality
    """
    points = np.asarray(points, dtype=np.float64)
    triangles = np.asarray(triangles, dtype=np.int64).reshape(-1, 3)
    quality = Quality(
        min_angle_gate_deg=None if min_angle_deg is None else float(min_angle_deg),
        max_radius_edge_ratio_gate=None if max_radius_edge_ratio is None else float(max_radius_edge_ratio),
    )
    failing = np.zeros(len(triangles), dtype=bool)
    if min_angle_deg is not None:
        cos2, quality.threshold_error_deg = min_angle_threshold(min_angle_deg)
        failing |= _below(points, triangles, cos2)
    if max_radius_edge_ratio is not None:
        failing |= _below(points, triangles, radius_edge_threshold(max_radius_edge_ratio))
    if not len(triangles):
        return quality
    with np.errstate(divide="ignore", invalid="ignore"):
        angles = triangle_angles_deg(points, triangles)
        min_angles = angles.min(axis=1)
        ratios = 1.0 / (2.0 * np.sin(np.radians(min_angles)))
    quality.min_angle_deg = float(min_angles.min())
    quality.max_angle_deg = float(angles.max())
    quality.max_radius_edge_ratio = float(ratios.max())
    quality.histogram = np.histogram(np.clip(min_angles, 0, 60), bins=HISTOGRAM_EDGES_DEG)[0].tolist()
    quality.worst = _named(points, triangles, np.arange(len(triangles)), min_angles, ratios)
    failing_ids = np.flatnonzero(failing)
    quality.failing_ids = failing_ids
    quality.failing_count = len(failing_ids)
    quality.failing = _named(points, triangles, failing_ids, min_angles, ratios)
    return quality


def combine(parts: list[Quality]) -> Quality:
    """The :class:`Quality` of a mesh from those of its parts (disjoint sets of its triangles).

    Each part's rows must name the mesh's own triangle and vertex ids. The
    result is what :func:`assess` gives on the whole mesh, but for
    ``failing_ids``, which it leaves empty (a part keeps its own).
    """
    first = parts[0]
    quality = Quality(
        min_angle_deg=min(p.min_angle_deg for p in parts),
        max_angle_deg=max(p.max_angle_deg for p in parts),
        max_radius_edge_ratio=max(p.max_radius_edge_ratio for p in parts),
        histogram=np.sum([p.histogram for p in parts], axis=0).tolist(),
        min_angle_gate_deg=first.min_angle_gate_deg,
        max_radius_edge_ratio_gate=first.max_radius_edge_ratio_gate,
        threshold_error_deg=first.threshold_error_deg,
        failing_count=sum(p.failing_count for p in parts),
    )

    def worst(rows: list[dict[str, Any]]) -> list[dict[str, Any]]:  # as _named orders them
        return sorted(rows, key=lambda row: (row["min_angle_deg"], row["triangle"]))[:WORST_NAMED]

    quality.worst = worst([row for p in parts for row in p.worst])
    quality.failing = worst([row for p in parts for row in p.failing])
    return quality
