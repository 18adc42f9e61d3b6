"""The check of a mesh on the compiled engine: one pass per step, no temporaries.

The numpy paths in :mod:`delcheck.mesh`, :mod:`delcheck.validity` and
:mod:`delcheck._star` are the reference; the loops of the C extension
:mod:`delcheck._core` compute the same arrays in O(m). Each predicate call
there is the exact filtered predicate of ``_core``; a call it cannot decide
(coordinates spanning extreme exponent ranges) is marked ``UNDECIDED`` here
and settled by the caller with the Python-integer path.

Before them, :func:`scan_arrays` copies the triangles and flags, in one
pass, what the validation's cheap numpy tests would find (non-finite
coordinates, indices out of range, repeated indices), so those tests run
only to explain a flag.

Every step of the check (orientation, pairing, in-circle signs) is one call
of ``_core.check_part``, split into parts run on as many threads (the
extension releases the GIL), each part taking a slice of the triangles and
their half-edges. The arrays are the same whatever the split. Vertex ids in
random order make these loops wait on memory; they ask for the reads they
will make a few dozen iterations ahead (a prefetch hint, no effect on results).

Importing this module without the extension raises ImportError
(:func:`delcheck.engine.fast_kernels` never does).

A call runs in ``parts`` threads (one by default); how many pays is the
engine's policy (:func:`delcheck.engine.threads`), which the callers pass
in: a kernel module does not import the policy module above it.
"""

from __future__ import annotations

import threading

import numpy as np

from . import _core

__all__ = [
    "scan_arrays",
    "check_arrays",
    "pair_halfedges_fast",
    "orient_triangles_fast",
    "incircle_halfedges_fast",
    "hull_candidates_fast",
    "plain_range",
    "UNDECIDED",
    "NONFINITE",
    "OUT_OF_RANGE",
    "REPEATED",
    "PLAIN",
]


UNDECIDED = _core.UNDECIDED
# Flags of :func:`scan_arrays`: what the numpy passes of the validation must
# explain, and PLAIN for :func:`check_arrays`.
NONFINITE = _core.NONFINITE
OUT_OF_RANGE = _core.OUT_OF_RANGE
REPEATED = _core.REPEATED
PLAIN = _core.PLAIN

# The packed bucket words of the pairing hold vertex ids and half-edge ids up to these.
_MAX_PACKED_VERTEX = _core.MAX_PACKED_VERTEX
_MAX_PACKED_HALFEDGE = _core.MAX_PACKED_HALFEDGE

# The steps of the check, each one call of _core.check_part. Pairing is a
# counting sort of the half-edges on their smaller endpoint (_COUNT, _OFFSETS,
# _SCATTER) and a scan of each vertex's bucket (_MATCH).
_ORIENT = _core.STEP_ORIENT
_COUNT = _core.STEP_COUNT
_ORIENT_COUNT = _core.STEP_ORIENT_COUNT
_OFFSETS = _core.STEP_OFFSETS
_SCATTER = _core.STEP_SCATTER
_MATCH = _core.STEP_MATCH
_INCIRCLE = _core.STEP_INCIRCLE

_check_part = _core.check_part

# What _check_steps did: every step asked for, or where it stopped.
_STEPS_DONE, _NOT_COUNTER_CLOCKWISE, _NOT_PAIRED = 0, 1, 2


def plain_range(xy: np.ndarray) -> bool:
    """Are all coordinates of ``xy`` (float64, (n, 2)) 0 or of magnitude within [2**-197, 2**248]?

    Then every coordinate difference is within both filters' range guards,
    and the kernels skip them (the same verdicts, fewer instructions).
    """
    return bool(_core.plain_range(np.ascontiguousarray(xy, dtype=np.float64)))


def scan_arrays(points: np.ndarray, triangles: np.ndarray, *, copy: bool = True):
    """The int64 triangles and the cheap checks of every coordinate and index, in one pass.

    The checks of :func:`delcheck.validity.validate` before the orientation,
    each a numpy pass over the arrays there, share this one pass (with the
    copy) and only flag; the caller's numpy passes then explain a flag.

    Parameters
    ----------
    points : ndarray of float64, shape (n, k)
    triangles : ndarray of int, shape (m, 3)
        Never written into.
    copy : bool, default True
        As for :func:`delcheck.validity.validate`: with False, int64
        ``triangles`` are returned themselves.

    Returns
    -------
    triangles : ndarray of int64, shape (m, 3)
        ``triangles.astype(np.int64, copy=copy)``.
    flags : int
        ``NONFINITE`` when some coordinate is NaN or infinite, ``OUT_OF_RANGE``
        when some index is outside ``[0, n)``, ``REPEATED`` when a triangle
        with indices in range repeats one. Without ``NONFINITE``, ``PLAIN``
        exactly when :func:`plain_range` holds (the
        ``plain`` of :func:`check_arrays`).
    used : ndarray of bool, shape (n,)
        The vertices of the triangles whose indices are all in range.
    """
    points = np.ascontiguousarray(points, dtype=np.float64)
    copying = copy and triangles.dtype == np.int64 and triangles.flags.c_contiguous
    if copying:
        source, out = triangles, np.empty(triangles.shape, dtype=np.int64)  # the pass copies
    else:
        out = triangles.astype(np.int64, copy=copy)
        source = np.ascontiguousarray(out)
    used = np.zeros(len(points), dtype=np.bool_)
    flags = int(_core.scan(points, source, out if copying else source, used, copying))
    return out, flags, used


def _in_parts(step: int, parts: int, *args) -> list[int]:
    """Run one step as ``parts`` calls of :func:`_check_part`, one per thread; their statuses.

    The kernels release the GIL, so the parts run on as many cores. This
    thread runs part 0 and waits for the others.
    """
    statuses = [0] * parts
    errors: list[BaseException] = []

    def run(k: int) -> None:
        try:
            statuses[k] = int(_check_part(step, k, parts, *args))
        except BaseException as exc:  # noqa: BLE001 - re-raised in the calling thread
            errors.append(exc)

    workers = [threading.Thread(target=run, args=(k,), name=f"delcheck-check-{k}") for k in range(1, parts)]
    for worker in workers:
        worker.start()
    run(0)
    for worker in workers:
        worker.join()
    if errors:
        raise errors[0]
    return statuses


def _check_steps(
    points,
    triangles,
    orientation,
    halfedges,
    signs,
    parts: int,
    *,
    orient: bool,
    pair: bool,
    incircle: bool,
    plain: bool | None = None,
) -> int:
    """Orientation, pairing and in-circle signs, each step split over ``parts`` threads.

    Stops after the orientation (returns :data:`_NOT_COUNTER_CLOCKWISE`) when
    some triangle is not strictly counter-clockwise, and after the pairing
    (returns :data:`_NOT_PAIRED`) when it fails; returns :data:`_STEPS_DONE`
    when every step asked for ran. The arrays are the same for
    every ``parts``. ``plain``: :func:`plain_range` of
    ``points``, when the caller knows it (else computed here, once).
    """
    if parts < 1:
        raise ValueError("parts must be at least 1")
    if plain is None:
        plain = bool(plain_range(points)) if orient or incircle else False  # (pairing reads no point)
    counts = np.empty((parts, len(points) if pair else 0), dtype=np.int64)
    bucket = np.empty(len(halfedges) if pair else 0, dtype=np.int64)
    args = (points, triangles, orientation, halfedges, signs, counts, bucket, bool(plain))
    first = _ORIENT_COUNT if orient and pair else (_ORIENT if orient else _COUNT)
    if (orient or pair) and any(_in_parts(first, parts, *args)):
        return _NOT_COUNTER_CLOCKWISE
    if pair:
        if len(points) > _MAX_PACKED_VERTEX or len(halfedges) > _MAX_PACKED_HALFEDGE:
            return _NOT_PAIRED  # beyond the packed bucket words: the numpy path pairs them
        if _check_part(_OFFSETS, 0, parts, *args) != 0:
            return _NOT_PAIRED
        _in_parts(_SCATTER, parts, *args)
        if any(_in_parts(_MATCH, parts, *args)):
            return _NOT_PAIRED
        del args, bucket  # its memory is free again for the signs' step and the caller
    if incircle:
        _in_parts(
            _INCIRCLE,
            parts,
            points,
            triangles,
            orientation,
            halfedges,
            signs,
            counts,
            np.empty(0, dtype=np.int64),
            bool(plain),
        )
    return _STEPS_DONE


def check_arrays(
    points: np.ndarray,
    triangles: np.ndarray,
    *,
    parts: int = 1,
    incircle: bool = True,
    plain: bool | None = None,
):
    """Orientation, twins and in-circle signs of a mesh in one compiled pass.

    Parameters
    ----------
    points : ndarray of float64, shape (n, 2)
    triangles : ndarray of int, shape (m, 3)
    parts : int, optional
        Threads to split the work over; by default
        :func:`delcheck.engine.threads`. The result does not depend on it.
    incircle : bool, default True
        With False, the in-circle step is skipped and ``signs`` is None.
    plain : bool, optional
        :func:`plain_range` of ``points``, when known
        (:func:`scan_arrays` gives it); by default computed here.

    Returns
    -------
    orientation : ndarray of int8, shape (m,)
    halfedges : ndarray of int64, shape (3m,) or None
        None unless every triangle is counter-clockwise and pairing succeeded.
    signs : ndarray of int8, shape (3m,) or None
        As :func:`incircle_halfedges_fast`, when ``halfedges`` is not None
        (and ``incircle``).
    """
    points = np.ascontiguousarray(points)
    triangles = np.ascontiguousarray(triangles, dtype=np.int64)
    orientation = np.empty(len(triangles), dtype=np.int8)
    halfedges = np.empty(3 * len(triangles), dtype=np.int64)  # all written when pairing succeeds
    signs = np.empty(3 * len(triangles) if incircle else 0, dtype=np.int8)
    status = _check_steps(
        points, triangles, orientation, halfedges, signs, parts, orient=True, pair=True, incircle=incircle, plain=plain
    )
    if status != _STEPS_DONE:
        return orientation, None, None
    return orientation, halfedges, signs if incircle else None


def pair_halfedges_fast(triangles: np.ndarray, n_points: int, *, parts: int = 1) -> np.ndarray | None:
    """Twins of every half-edge, or None when the mesh needs the numpy path.

    Parameters
    ----------
    triangles : ndarray of int64, shape (m, 3)
    n_points : int
    parts : int, optional
        As for :func:`check_arrays`.

    Returns
    -------
    ndarray of int64, shape (3m,) or None
        As :attr:`delcheck.mesh.HalfedgePairing.halfedges`; None when some
        edge is non-manifold or folded (call :func:`delcheck.mesh.pair_halfedges`
        for the findings) or a vertex has too many edges for this method.
    """
    triangles = np.ascontiguousarray(triangles, dtype=np.int64)
    halfedges = np.empty(triangles.size, dtype=np.int64)  # all written when pairing succeeds
    points = np.empty((int(n_points), 2))  # only its length is read
    unused = np.empty(0, dtype=np.int8)
    status = _check_steps(points, triangles, unused, halfedges, unused, parts, orient=False, pair=True, incircle=False)
    return halfedges if status == _STEPS_DONE else None


def orient_triangles_fast(points: np.ndarray, triangles: np.ndarray) -> np.ndarray:
    """``orient2d`` of every triangle; may hold ``UNDECIDED`` (int8, shape (m,))."""
    out = np.empty(len(triangles), dtype=np.int8)
    unused = np.empty(0, dtype=np.int64)
    _check_steps(
        np.ascontiguousarray(points),
        np.ascontiguousarray(triangles, dtype=np.int64),
        out,
        unused,
        np.empty(0, dtype=np.int8),
        1,
        orient=True,
        pair=False,
        incircle=False,
    )
    return out


def incircle_halfedges_fast(
    points: np.ndarray, triangles: np.ndarray, halfedges: np.ndarray, *, parts: int = 1
) -> np.ndarray:
    """The in-circle sign of every interior half-edge ``e < halfedges[e]``.

    Returns
    -------
    ndarray of int8, shape (3m,)
        The sign for each tested half-edge, ``-1`` for the others (boundary
        half-edges and the larger twin); may hold ``UNDECIDED``.
    """
    out = np.empty(len(halfedges), dtype=np.int8)
    _check_steps(
        np.ascontiguousarray(points),
        np.ascontiguousarray(triangles, dtype=np.int64),
        np.empty(0, dtype=np.int8),
        np.ascontiguousarray(halfedges, dtype=np.int64),
        out,
        parts,
        orient=False,
        pair=False,
        incircle=True,
    )
    return out


def hull_candidates_fast(points: np.ndarray, directions: np.ndarray) -> np.ndarray | None:
    """Ids of the points that may be convex hull corners (the others provably are not).

    Returns None when the filter polygon needs the exact integer path.
    """
    outside = np.empty(len(points), dtype=np.int8)
    status = _core.hull_candidates(
        np.ascontiguousarray(points, dtype=np.float64),
        np.ascontiguousarray(directions[:, 0]),
        np.ascontiguousarray(directions[:, 1]),
        outside,
    )
    if status < 0:
        return None
    candidates = np.flatnonzero(outside)
    undecided = outside[candidates] == UNDECIDED
    if undecided.any():
        return None
    return candidates
