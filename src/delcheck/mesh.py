"""The triangulation as flat arrays, in Delaunator's layout.

A mesh is ``points`` (n, 2) float64, ``triangles`` (m, 3) int64 in
counter-clockwise order, and ``halfedges`` (3m,) int64. Half-edge ``e`` is the
directed edge from ``triangles.flat[e]`` to ``triangles.flat[next_halfedge(e)]``
inside triangle ``e // 3``; ``halfedges[e]`` is its twin in the neighbouring
triangle, or -1 on the boundary.

>>> import numpy as np
>>> tris = np.array([[0, 1, 2], [0, 2, 3]])
>>> pairing = pair_halfedges(tris, 4)
>>> pairing.halfedges
array([-1, -1,  3,  2, -1, -1])
>>> next_halfedge(np.arange(6))
array([1, 2, 0, 4, 5, 3])
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import overload

import numpy as np

__all__ = [
    "Mesh",
    "HalfedgePairing",
    "next_halfedge",
    "prev_halfedge",
    "pair_halfedges",
    "edge_endpoints",
    "unique_edges",
    "duplicate_groups",
]


@overload
def next_halfedge(e: int) -> int: ...
@overload
def next_halfedge(e: np.ndarray) -> np.ndarray: ...
def next_halfedge(e):
    """The next half-edge inside the same triangle (counter-clockwise): an int for an int.

    >>> next_halfedge(5), prev_halfedge(3)
    (3, 5)
    """
    if isinstance(e, (int, np.integer)):
        return e - 2 if e % 3 == 2 else e + 1
    e = np.asarray(e)
    return np.where(e % 3 == 2, e - 2, e + 1)


@overload
def prev_halfedge(e: int) -> int: ...
@overload
def prev_halfedge(e: np.ndarray) -> np.ndarray: ...
def prev_halfedge(e):
    """The previous half-edge inside the same triangle: an int for an int."""
    if isinstance(e, (int, np.integer)):
        return e + 2 if e % 3 == 0 else e - 1
    e = np.asarray(e)
    return np.where(e % 3 == 0, e + 2, e - 1)


def duplicate_groups(points: np.ndarray) -> np.ndarray:
    """Map each vertex to the lowest-numbered vertex with identical coordinates.

    Coordinates are compared with ``==``: ``-0.0`` equals ``0.0``, and a NaN
    equals nothing, so a vertex with a NaN coordinate is its own group.

    >>> duplicate_groups(np.array([[0.0, 1.0], [2.0, 3.0], [0.0, 1.0]]))
    array([0, 1, 0])
    """
    n = len(points)
    # Most point sets have distinct x coordinates: one float sort proves it.
    xs = np.sort(points[:, 0])
    if not (xs[1:] == xs[:-1]).any():
        return np.arange(n)
    # Grids repeat x but not (x, y): one sort of a 64-bit mix of both proves
    # that (distinct mixes are distinct points; -0.0 counts as 0.0, as in ==).
    # Equal mixes, duplicates or a collision, take the exact path below.
    with np.errstate(over="ignore"):
        bx = (points[:, 0] + 0.0).view(np.uint64)
        by = (points[:, 1] + 0.0).view(np.uint64)
        mix = np.sort(bx * np.uint64(0x9E3779B97F4A7C15) ^ (by * np.uint64(0xC2B2AE3D27D4EB4F) >> np.uint64(7)) ^ by)
    if not (mix[1:] == mix[:-1]).any():
        return np.arange(n)
    order = np.lexsort((np.arange(n), points[:, 1], points[:, 0]))
    sp = points[order]
    new_group = np.r_[True, (sp[1:] != sp[:-1]).any(axis=1)]
    group_id = np.cumsum(new_group) - 1
    representative = order[np.flatnonzero(new_group)][group_id]
    vertex_map = np.empty(n, dtype=np.int64)
    vertex_map[order] = representative
    return vertex_map


def edge_endpoints(triangles: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Start and end vertex of every half-edge.

    Parameters
    ----------
    triangles : ndarray of int64, shape (m, 3)

    Returns
    -------
    start, end : ndarray of int64, shape (3m,)
    """
    start = triangles.reshape(-1)
    end = triangles[:, [1, 2, 0]].reshape(-1)
    return start, end


def opposite_vertices(triangles: np.ndarray) -> np.ndarray:
    """The vertex opposite every half-edge (the third of its triangle), shape (3m,), as ``edge_endpoints``."""
    return triangles[:, [2, 0, 1]].reshape(-1)


def unique_edges(triangles: np.ndarray) -> np.ndarray:
    """Every undirected edge once, as ``(i, j)`` rows with ``i < j``, sorted.

    >>> unique_edges(np.array([[0, 1, 2], [0, 2, 3]])).tolist()
    [[0, 1], [0, 2], [0, 3], [1, 2], [2, 3]]
    """
    if len(triangles) == 0:
        return np.zeros((0, 2), dtype=np.int64)
    start, end = edge_endpoints(triangles)
    return np.unique(np.stack([np.minimum(start, end), np.maximum(start, end)], axis=1), axis=0)


@dataclass(frozen=True)
class HalfedgePairing:
    """Twins found by :func:`pair_halfedges`, and the edges that have none legally.

    Attributes
    ----------
    halfedges : ndarray of int64, shape (3m,)
        Twin of each half-edge, -1 where the edge is on the boundary or is not
        manifold.
    non_manifold : ndarray of int64, shape (k, 2)
        Undirected edges ``(i, j)``, ``i < j``, used by more than two triangles.
    same_side : ndarray of int64, shape (k, 2)
        Undirected edges used by exactly two triangles that run it in the same
        direction: after counter-clockwise orientation, the two triangles lie
        on the same side of it (a fold).
    """

    halfedges: np.ndarray
    non_manifold: np.ndarray
    same_side: np.ndarray


def pair_halfedges(triangles: np.ndarray, n_points: int) -> HalfedgePairing:
    """Pair each half-edge with its twin by sorting undirected edge keys.

    Parameters
    ----------
    triangles : ndarray of int64, shape (m, 3)
        Vertex ids in ``[0, n_points)``.
    n_points : int

    Returns
    -------
    HalfedgePairing
    """
    start, end = edge_endpoints(np.asarray(triangles, dtype=np.int64))
    lo = np.minimum(start, end)
    hi = np.maximum(start, end)
    key = lo * np.int64(max(n_points, 1)) + hi
    order = np.argsort(key, kind="stable")
    sorted_key = key[order]
    group_start = np.flatnonzero(np.r_[True, sorted_key[1:] != sorted_key[:-1]])
    group_size = np.diff(np.r_[group_start, len(key)])

    halfedges = np.full(len(key), -1, dtype=np.int64)
    pairs = group_start[group_size == 2]
    e1, e2 = order[pairs], order[pairs + 1]
    opposite = start[e1] == end[e2]
    halfedges[e1[opposite]] = e2[opposite]
    halfedges[e2[opposite]] = e1[opposite]

    same = e1[~opposite]
    multi = order[group_start[group_size > 2]]
    return HalfedgePairing(
        halfedges=halfedges,
        non_manifold=np.stack([lo[multi], hi[multi]], axis=1),
        same_side=np.stack([lo[same], hi[same]], axis=1),
    )


@dataclass(frozen=True)
class Mesh:
    """A valid, counter-clockwise triangulation as flat arrays.

    Attributes
    ----------
    points : ndarray of float64, shape (n, 2)
    triangles : ndarray of int64, shape (m, 3)
        Counter-clockwise vertex ids.
    halfedges : ndarray of int64, shape (3m,)
        Twin of each half-edge, -1 on the boundary.
    """

    points: np.ndarray
    triangles: np.ndarray
    halfedges: np.ndarray

    @classmethod
    def from_triangles(cls, points: np.ndarray, triangles: np.ndarray) -> Mesh:
        """Build the half-edge twins of counter-clockwise, manifold ``triangles``."""
        points = np.asarray(points, dtype=np.float64)
        triangles = np.asarray(triangles, dtype=np.int64).reshape(-1, 3)
        return cls(points, triangles, pair_halfedges(triangles, len(points)).halfedges)

    @property
    def n_points(self) -> int:
        return len(self.points)

    @property
    def n_triangles(self) -> int:
        return len(self.triangles)

    def boundary_halfedges(self) -> np.ndarray:
        """Ids of the half-edges with no twin (the boundary, triangle on their left)."""
        return np.flatnonzero(self.halfedges < 0)
