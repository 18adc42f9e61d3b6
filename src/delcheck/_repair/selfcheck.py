"""The exact self-check of a repair's result: a wrong result is never returned.

The result is re-verified independently of how it was made:
:func:`delcheck.check.verify` in general; on the input's own points and
proven hull, :func:`check_on_hull` (the same tests without the parts that
cannot have changed), and when flips alone made the result,
:func:`check_flips` (only where the result differs from the input). Either
returns None when unsure, and :func:`delcheck.check.verify` decides then.
"""

from __future__ import annotations

import time

import numpy as np

from .. import check, engine
from ..errors import InternalError
from ..findings import ERROR
from ..mesh import next_halfedge
from ..report import Report
from .kernels import kernels
from .result import FlipReference, RepairResult


def boundary_keys(triangles: np.ndarray, halfedges: np.ndarray, n: int) -> np.ndarray:
    """The boundary half-edges ``a -> b`` (those without a twin) as sorted keys ``a * n + b`` (int64)."""
    flat = triangles.reshape(-1)
    b = np.flatnonzero(halfedges < 0)
    return np.sort(flat[b] * np.int64(n) + flat[next_halfedge(b)])


def check_on_hull(points: np.ndarray, triangles: np.ndarray, hull_keys: np.ndarray, parts: int = 1) -> Report | None:
    """The exact self-check of a result on the input's own points and hull; None when unsure.

    Everything that the result could get wrong is recomputed from the arrays
    to be written, independently of how they were made
    (:func:`delcheck._fastcheck.check_arrays`): every triangle strictly
    counter-clockwise, twins paired afresh (each edge used once, or twice in
    opposite directions), and the exact in-circle test on every interior
    edge; then every point used, and the boundary half-edges. What cannot
    have changed is not redone: the points are the input's, bit for bit,
    already found free of NaN and duplicates, and the input's boundary,
    ``hull_keys`` (:func:`boundary_keys`), was proved to be the convex hull:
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
        :func:`boundary_keys` of the validated input.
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
    n, m = len(points), len(triangles)
    fast = engine.fast_kernels(m)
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
    if not used.all() or not np.array_equal(boundary_keys(tris, halfedges, n), hull_keys):
        return None
    return _delaunay_over_hull(n, m, len(hull_keys), int(np.count_nonzero(signs == 0)))


def _delaunay_over_hull(n: int, m: int, boundary: int, cocircular: int) -> Report:
    """The report of a result proved Delaunay: every point used, its boundary the input's hull."""
    return Report(
        points=n,
        triangles=m,
        mode="delaunay",
        delaunay=True,
        valid=True,
        boundary_is_convex_hull=True,
        interior_edges=(3 * m - boundary) // 2,
        cocircular_edges=cocircular,
    )


def check_flips(
    points: np.ndarray,
    triangles: np.ndarray,
    halfedges: np.ndarray,
    reference: tuple[np.ndarray, np.ndarray],
    hull_keys: np.ndarray,
) -> Report | None:
    """The exact self-check of a result flips alone made from a validated input; None when unsure.

    The same facts as :func:`check_on_hull`, recomputed where the result
    differs from the input (the ``check_flipped`` kernel):
    every triangle in a slot whose row changed is tested for strict
    counter-clockwise orientation, and every edge with a changed triangle on
    either side gets the exact in-circle test. An edge between two slots
    whose rows are the input's, exactly, is the input's edge between the
    same two triangles (a valid triangulation has one triangle on each side
    of an edge), so the input's exact sign for it stands when it was not
    failing. The twins the flips left are not trusted: each one is verified
    (an involution with reversed endpoints), which with strictly
    counter-clockwise triangles is all the covering argument of
    :func:`check_on_hull` needs; then every point used, and the boundary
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
        :func:`boundary_keys` of the validated input.

    Returns
    -------
    Report or None
        As :func:`check_on_hull`; None for anything else (something wrong,
        an undecided predicate, arrays of another shape), for
        :func:`delcheck.check.verify` to decide.
    """
    ref_tris, ref_signs = reference
    n, m = len(points), len(triangles)
    if m == 0 or ref_tris.shape != (m, 3) or halfedges.shape != (3 * m,) or ref_signs.shape != (3 * m,):
        return None
    flat = np.ascontiguousarray(triangles, dtype=np.int64).reshape(-1)
    rk = kernels()
    status, boundary, cocircular = rk.check_flipped(
        np.ascontiguousarray(points),
        flat,
        np.ascontiguousarray(halfedges, dtype=np.int64),
        np.ascontiguousarray(ref_tris, dtype=np.int64).reshape(-1),
        np.ascontiguousarray(ref_signs, dtype=np.int8),
        np.zeros(n, dtype=np.uint8),
        np.empty(m, dtype=np.uint8),
    )
    if status != rk.CHECK_OK or boundary != len(hull_keys):
        return None
    if not np.array_equal(boundary_keys(flat, halfedges, n), hull_keys):
        return None
    return _delaunay_over_hull(n, m, boundary, int(cocircular))


def self_check(
    result: RepairResult,
    merge_duplicates: bool,
    expected_unused: np.ndarray | None,
    hull_keys: np.ndarray | None = None,
    parts: int = 1,
    flipped: FlipReference | None = None,
) -> None:
    """Re-verify the result exactly; raise InternalError rather than return a wrong one.

    ``hull_keys``: the input's boundary half-edges when the input covered
    its convex hull (default mode, no merged vertices): then
    :func:`check_flips` (given ``flipped``, when flips alone made the
    result) or else :func:`check_on_hull` may
    accept the result, and otherwise (or when it is unsure)
    :func:`delcheck.check.verify` decides. ``parts``: threads for
    :func:`check_on_hull`.
    """
    if hull_keys is not None and result.mode == "delaunay":
        t = time.perf_counter()
        if flipped is not None:
            reference = (flipped.triangles, flipped.signs)
            report = check_flips(result.points, result.triangles, flipped.halfedges, reference, hull_keys)
        else:
            report = check_on_hull(result.points, result.triangles, hull_keys, parts)
        if report is not None:
            report.seconds = time.perf_counter() - t
            result.check = report
            return
    report = check.verify(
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
