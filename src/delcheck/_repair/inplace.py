"""Repair a valid mesh in its own connectivity: fill the hull, flip, insert the unused points.

Or, for a large mesh far from Delaunay, rebuild it into the input's slots
(:mod:`delcheck._repair.far`, :func:`delcheck._repair.rebuild.place_rebuilt`).
"""

from __future__ import annotations

import numpy as np

from .. import engine
from ..errors import InvalidMeshError
from ..mesh import Mesh
from ..validity import Validation
from . import cpu, far
from .far import Speculation
from .rebuild import place_rebuilt
from .result import FlipReference, InPlace, RebuildInstead
from .stats import flip_stats, halfedge_keys, member, sorted_unique, stats_in_place
from .steps import fill_hull, hilbert_order, insert_points
from .work import Work


def _fix_constraints(w: Work, tris: np.ndarray, lines_in: np.ndarray, vertex_map: np.ndarray) -> set[tuple[int, int]]:
    """Mark the constraint segments ``lines_in`` fixed in ``w``; returns them as ``(min, max)`` vertex pairs.

    Raises InvalidMeshError for a segment whose ends were merged into one
    vertex or that is not an edge of ``tris``: repair does not insert segments.
    """
    n = len(vertex_map)
    a, b = vertex_map[lines_in[:, 0]], vertex_map[lines_in[:, 1]]
    if (a == b).any():
        raise InvalidMeshError(f"{int((a == b).sum())} line cells join vertices that were merged into one")
    keys = sorted_unique(np.minimum(a, b) * np.int64(n) + np.maximum(a, b))
    he_keys = halfedge_keys(tris, n)
    missing = keys[~member(keys, sorted_unique(he_keys))]
    if len(missing):
        i, j = int(missing[0] // n), int(missing[0] % n)
        raise InvalidMeshError(
            f"{len(missing)} constraint segments are not edges of the triangulation, e.g. ({i}, {j}); "
            "repair does not insert segments"
        )
    w.fixed[: 3 * len(tris)] = member(he_keys, keys).astype(np.uint8)
    return {(int(k // n), int(k % n)) for k in keys}


def _lines_array(line_set: set[tuple[int, int]]) -> np.ndarray:
    return np.array(sorted(line_set), dtype=np.int64).reshape(-1, 2)


def repair_in_place(
    points: np.ndarray,
    mesh: Mesh,
    validation: Validation,
    lines_in: np.ndarray,
    vertex_map: np.ndarray,
    constrained: bool,
    speculation: Speculation | None = None,
    original: np.ndarray | None = None,
    far_hint: bool = False,
) -> InPlace:
    """Fill, flip and insert on a valid mesh.

    When the mesh only needs flips (it covers the convex hull and uses every
    point), the loop starts from the edges the check found failing, and the
    flips are tracked for the statistics. On a large mesh far from Delaunay
    (``far_hint`` from :func:`~delcheck._repair.far.looks_far` and many
    failing edges, or the flips foreseen exceed
    :data:`~delcheck._repair.far.FAR_FLIPS_PER_VERTEX` per vertex) the
    Delaunay triangulation is built from the points instead and put into the
    input's slots (:func:`~delcheck._repair.rebuild.place_rebuilt`): when that
    build met no cocircular quadruple, the Delaunay triangulation is unique,
    so it is exactly what the flips would have reached; otherwise the input's
    Delaunay edges are brought into it. (Each choice depends on the input
    alone: the output is deterministic.)

    ``speculation``: stopped as soon as it is not needed. ``original``: when
    not None, an array equal to ``mesh.triangles`` (the same rows, in the
    same vertex order), kept intact for the statistics, so that the flips may
    work in the mesh's own arrays.

    Raises
    ------
    RebuildInstead
        The default mode's hull cannot be closed by ears, or the mesh has
        several components: the caller builds from the points.
    InvalidMeshError
        A constraint segment is not an edge of the mesh.
    """
    n = len(points)
    tris = mesh.triangles
    m = len(tris)
    unused = validation.unused_points
    signs = validation.halfedge_signs
    large = m >= engine.REPAIR_LARGE_TRIANGLES
    fast = engine.fast_kernels(m) if large else None

    def exact_signs() -> np.ndarray:
        assert fast is not None
        return fast.incircle_halfedges_fast(points, tris, mesh.halfedges, parts=engine.threads(len(tris)))

    sampled = False  # the signs are a placeholder: the far path was chosen on a sample's signs
    if signs is None and fast is not None:
        if (
            far_hint
            and not constrained
            and not len(unused)
            and validation.boundary_is_convex_hull
            and far.sample_failing(points, tris, mesh.halfedges) >= far.FAR_FAILING_FRACTION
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
    flags = None
    if plain:  # flips only, in the mesh's arrays
        if original is None:
            original = tris.copy()
        w = Work(points, tris, mesh.halfedges, m, adopt=True)
        flags = w.rk.edge_flags(mesh.halfedges, signs) if large else None
        tris = original
    else:
        w = Work(points, tris, mesh.halfedges, m + 2 * len(unused) + 16)

    line_set: set[tuple[int, int]] = set()
    if constrained and len(lines_in):
        line_set = _fix_constraints(w, tris, lines_in, vertex_map)

    convex_fill = True  # the (filled) domain is one convex loop: walks cannot get stuck
    if not constrained:
        if not validation.boundary_is_convex_hull or len(unused):
            complete, loops = fill_hull(w, mark_outside=False)
            if not complete:
                raise RebuildInstead(
                    "the boundary could not be closed to the convex hull by ears: rebuilt from the points"
                )
            if loops > 1:
                raise RebuildInstead(f"the mesh has {loops} separate components: rebuilt from the points")
    elif len(unused):
        m0 = w.m
        complete, loops = fill_hull(w, mark_outside=True)
        convex_fill = complete and loops == 1
        # Nothing outside the domain is ever flipped, nor the domain's boundary.
        fill = np.arange(3 * m0, 3 * w.m)
        w.fixed[fill] = 1
        tw = w.H[fill]
        w.fixed[tw[tw >= 0]] = 1

    if signs is not None and w.m == m:
        w.push_failing(signs)
    else:
        w.push_all()
    if w.m == m and not len(unused):  # flips only
        w.start_tracking()
        if sampled:
            assert flags is not None
            placed = place_rebuilt(
                points,
                tris,
                flags,
                vertex_map,
                w,
                speculation,
                exact_flags=lambda: w.rk.edge_flags(mesh.halfedges, exact_signs()),
            )
            if placed is not None:
                return placed
            signs = exact_signs()  # the flips after all, from the failing edges
            w.push_failing(signs)
        elif plain and flags is not None:
            assert signs is not None
            w.split_first_pass(threaded=speculation is None and cpu.second_core_idle())
            failing = np.count_nonzero(signs == 1)
            if (far_hint and failing >= far.FAR_FAILING_FRACTION * 1.5 * m) or not w.lawson(
                limit=int(far.FAR_FLIPS_PER_VERTEX * (m + 2) // 2)
            ):
                placed = place_rebuilt(points, tris, flags, vertex_map, w, speculation)
                if placed is not None:
                    return placed
        if speculation is not None:
            speculation.stop()
        w.lawson()
        flipped = tris
        return InPlace(
            triangles=w.T[: 3 * w.m].reshape(-1, 3),
            lines=_lines_array(line_set) if constrained else np.zeros((0, 2), dtype=np.int64),
            expected_unused=np.zeros(0, dtype=np.int64),
            flips=w.flips,
            exact_fallbacks=w.exact_fallbacks,
            all_used=True,
            stats=lambda: flip_stats(w, flipped, n),
            flipped=FlipReference(w.H[: 3 * w.m], tris, signs) if plain and signs is not None else None,
        )

    if speculation is not None:
        speculation.stop()
    w.lawson()
    outside_points: list[int] = []
    if len(unused):
        outside_points = insert_points(w, hilbert_order(points, unused), constrained, convex_fill, line_set)
    keep = ~w.outside[: w.m]
    kept = tris
    return InPlace(
        triangles=w.triangles() if keep.all() else w.T[: 3 * w.m].reshape(-1, 3)[keep],
        lines=_lines_array(line_set) if constrained else np.zeros((0, 2), dtype=np.int64),
        expected_unused=np.array(sorted(outside_points), dtype=np.int64),
        flips=w.flips,
        exact_fallbacks=w.exact_fallbacks,
        all_used=False,
        stats=lambda: stats_in_place(w, keep, kept, n),
    )
