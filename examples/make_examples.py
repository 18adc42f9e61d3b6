"""Generate the example meshes in this directory.

Run from anywhere::

    python examples/make_examples.py

Every mesh is built with fixed seeds (numpy + Shewchuk's Triangle through the
``triangle`` package), written with :func:`delcheck.io.write_mesh`, and then
checked here independently of delcheck's own predicates: every in-circle and
orientation test below uses exact rational arithmetic (:class:`fractions.Fraction`
built from the stored float64 coordinates), and every file is read back with
meshio and compared with what was meant to be written.

Needs numpy, meshio, triangle and delcheck (``pip install -e '.[test]'``).
"""

from __future__ import annotations

import re
import sys
from fractions import Fraction
from pathlib import Path

import meshio
import numpy as np
import triangle

from delcheck.io import read_mesh, write_mesh

HERE = Path(__file__).resolve().parent

# ---------------------------------------------------------------------------
# Exact predicates (Fraction of a float is the float's exact value)


def _q(p) -> tuple[Fraction, Fraction]:
    return Fraction(float(p[0])), Fraction(float(p[1]))


def orient(a, b, c) -> int:
    """Sign of twice the signed area of (a, b, c): +1 counter-clockwise."""
    (ax, ay), (bx, by), (cx, cy) = _q(a), _q(b), _q(c)
    det = (bx - ax) * (cy - ay) - (by - ay) * (cx - ax)
    return (det > 0) - (det < 0)


def incircle(a, b, c, d) -> int:
    """+1 if d is strictly inside the circle through counter-clockwise a, b, c; 0 on it."""
    (ax, ay), (bx, by), (cx, cy), (dx, dy) = _q(a), _q(b), _q(c), _q(d)
    adx, ady, bdx, bdy, cdx, cdy = ax - dx, ay - dy, bx - dx, by - dy, cx - dx, cy - dy
    det = (
        (adx * adx + ady * ady) * (bdx * cdy - cdx * bdy)
        + (bdx * bdx + bdy * bdy) * (cdx * ady - adx * cdy)
        + (cdx * cdx + cdy * cdy) * (adx * bdy - bdx * ady)
    )
    return (det > 0) - (det < 0)


# ---------------------------------------------------------------------------
# Mesh helpers


def edge_map(tris: np.ndarray) -> dict[tuple[int, int], list[tuple[int, int]]]:
    """Undirected edge -> [(triangle index, opposite vertex), ...]."""
    edges: dict[tuple[int, int], list[tuple[int, int]]] = {}
    for t, (a, b, c) in enumerate(tris.tolist()):
        for u, v, w in ((a, b, c), (b, c, a), (c, a, b)):
            edges.setdefault((min(u, v), max(u, v)), []).append((t, w))
    return edges


def edge_incircle(xy: np.ndarray, edge: tuple[int, int], sides: list[tuple[int, int]]) -> int:
    """In-circle sign of the vertex across `edge` against the circle of the first triangle."""
    (_, c), (_, d) = sides
    a, b = edge
    if orient(xy[a], xy[b], xy[c]) < 0:
        a, b = b, a
    return incircle(xy[a], xy[b], xy[c], xy[d])


def check_triangulation(xy: np.ndarray, tris: np.ndarray) -> None:
    """Every triangle strictly counter-clockwise, every vertex used, every edge manifold."""
    assert all(orient(*xy[t]) > 0 for t in tris), "a triangle is not counter-clockwise"
    assert set(tris.ravel().tolist()) == set(range(len(xy))), "unused vertices"
    assert all(len(s) <= 2 for s in edge_map(tris).values()), "non-manifold edge"
    assert len(np.unique(xy, axis=0)) == len(xy), "duplicate vertices"


def local_delaunay_signs(xy: np.ndarray, tris: np.ndarray) -> dict[tuple[int, int], int]:
    """In-circle sign for every interior edge (> 0: not locally Delaunay)."""
    return {e: edge_incircle(xy, e, s) for e, s in edge_map(tris).items() if len(s) == 2}


def boundary_is_convex_hull(xy: np.ndarray, tris: np.ndarray) -> bool:
    """True if no vertex lies strictly outside any boundary edge."""
    for (a, b), sides in edge_map(tris).items():
        if len(sides) != 1:
            continue
        t, c = sides[0]
        if orient(xy[a], xy[b], xy[c]) < 0:
            a, b = b, a
        if any(orient(xy[a], xy[b], p) < 0 for p in xy):
            return False
    return True


def delaunay(xy: np.ndarray) -> np.ndarray:
    """Delaunay triangulation (of the convex hull) of `xy`, by Triangle."""
    out = triangle.triangulate({"vertices": xy}, "Q")
    assert np.array_equal(out["vertices"], xy), "Triangle moved or added vertices"
    return out["triangles"].astype(np.int64)


# ---------------------------------------------------------------------------
# Writing and reading back

# meshio's time stamp, or the comment of delcheck's own binary PLY writer (meshio's layout otherwise)
_STAMP = re.compile(rb"(comment|#) (?:Created by meshio|written by delcheck)[^\n]*\n")


def save(name: str, points: np.ndarray, tris: np.ndarray, **kwargs) -> Path:
    """Write with delcheck, drop meshio's time stamp (reproducible bytes), read back."""
    path = HERE / name
    write_mesh(path, points, tris, **kwargs)
    data = path.read_bytes()
    head, tail = data[:1024], data[1024:]
    head = _STAMP.sub(lambda m: m.group(1) + b" delcheck example, made by examples/make_examples.py\n", head, count=1)
    path.write_bytes(head + tail)

    mesh = meshio.read(path)
    got = mesh.get_cells_type("triangle")
    assert len(mesh.points) == len(points), (name, len(mesh.points))
    assert len(got) == len(tris) and np.array_equal(got, tris), name
    assert np.array_equal(mesh.points[:, : points.shape[1]], points), name
    ours = read_mesh(path)
    assert np.array_equal(ours.triangles, tris) and len(ours.points) == len(points), name
    print(f"{name}: {len(points)} vertices, {len(tris)} triangles")
    return path


# ---------------------------------------------------------------------------
# The examples


def make_delaunay() -> None:
    xy = np.random.default_rng(20240601).random((150, 2))
    tris = delaunay(xy)
    check_triangulation(xy, tris)
    assert boundary_is_convex_hull(xy, tris)
    signs = local_delaunay_signs(xy, tris)
    assert all(s < 0 for s in signs.values()), "expected a strictly Delaunay triangulation"
    save("delaunay.obj", xy, tris)


def make_non_delaunay(n_flips: int = 5) -> int:
    rng = np.random.default_rng(20240602)
    xy = rng.random((150, 2))
    tris = delaunay(xy)
    check_triangulation(xy, tris)
    assert all(s < 0 for s in local_delaunay_signs(xy, tris).values())

    edges = edge_map(tris)
    interior = sorted(e for e, s in edges.items() if len(s) == 2)
    touched: set[int] = set()
    flipped: list[tuple[int, int]] = []
    for k in rng.permutation(len(interior)):
        (a, b) = interior[k]
        (t1, c), (t2, d) = edges[(a, b)]
        if t1 in touched or t2 in touched:
            continue
        if orient(xy[a], xy[b], xy[c]) < 0:
            a, b = b, a  # now (a, b, c) counter-clockwise and d on the right of a->b
        # the quad a, d, b, c (counter-clockwise) must be strictly convex
        if not all(orient(xy[p], xy[q], xy[r]) > 0 for p, q, r in ((a, d, b), (d, b, c), (b, c, a), (c, a, d))):
            continue
        # after the flip the new edge c-d must be strictly non-Delaunay: b inside circle(c, a, d)
        if incircle(xy[c], xy[a], xy[d], xy[b]) <= 0:
            continue
        tris[t1] = (c, a, d)
        tris[t2] = (d, b, c)
        touched.update((t1, t2))
        flipped.append((min(c, d), max(c, d)))
        if len(flipped) == n_flips:
            break
    assert len(flipped) == n_flips

    check_triangulation(xy, tris)
    assert boundary_is_convex_hull(xy, tris)
    signs = local_delaunay_signs(xy, tris)
    bad = sorted(e for e, s in signs.items() if s > 0)
    assert set(flipped) <= set(bad), "a flipped edge is not strictly non-Delaunay"
    save("non_delaunay.ply", xy, tris, binary=False)
    print(f"  flipped edges {flipped}; {len(bad)} interior edges are not locally Delaunay: {bad}")
    return len(bad)


def make_domain_with_hole() -> None:
    # an L shape (non-convex) with a square hole; Triangle's -p gives a constrained
    # Delaunay triangulation of it, -q30 -a keep it so with Steiner points.
    outer = [(0, 0), (2, 0), (2, 1), (1, 1), (1, 2), (0, 2)]
    hole = [(0.3, 0.3), (0.7, 0.3), (0.7, 0.7), (0.3, 0.7)]
    vertices = np.array(outer + hole, dtype=float)
    ring = lambda start, k: [(start + i, start + (i + 1) % k) for i in range(k)]  # noqa: E731
    segments = np.array(ring(0, len(outer)) + ring(len(outer), len(hole)))
    out = triangle.triangulate(
        {"vertices": vertices, "segments": segments, "holes": np.array([[0.5, 0.5]])}, "pq30a0.02Q"
    )
    xy, tris = out["vertices"], out["triangles"].astype(np.int64)
    check_triangulation(xy, tris)
    assert not boundary_is_convex_hull(xy, tris)
    # every boundary edge is a (sub)segment; all interior edges locally Delaunay => CDT
    assert all(s <= 0 for s in local_delaunay_signs(xy, tris).values()), "not constrained Delaunay"
    save("domain_with_hole.off", xy, tris)


def make_terrain() -> None:
    rng = np.random.default_rng(20240604)
    xy = rng.random((300, 2)) * 100.0
    tris = delaunay(xy)
    check_triangulation(xy, tris)
    assert all(s < 0 for s in local_delaunay_signs(xy, tris).values())
    x, y = xy[:, 0], xy[:, 1]
    z = 20.0 * np.sin(x / 15.0) * np.cos(y / 20.0) + 0.1 * x + 5.0
    save("terrain.ply", np.column_stack([xy, z]), tris, point_data={"elevation": z.copy()})


def make_grid() -> None:
    i, j = np.meshgrid(np.arange(11), np.arange(11), indexing="ij")
    xy = np.column_stack([i.ravel() / 10, j.ravel() / 10])  # vertex 11*i + j at (i/10, j/10)
    tris = []
    for a in range(10):
        for b in range(10):
            v00, v10, v01, v11 = 11 * a + b, 11 * (a + 1) + b, 11 * a + b + 1, 11 * (a + 1) + b + 1
            tris += [(v00, v10, v11), (v00, v11, v01)]
    tris = np.array(tris, dtype=np.int64)
    check_triangulation(xy, tris)
    assert boundary_is_convex_hull(xy, tris)
    signs = local_delaunay_signs(xy, tris)
    diagonals = {(min(t[0], t[2]), max(t[0], t[2])) for t in tris[::2].tolist()}
    assert all(signs[e] == 0 for e in diagonals), "a diagonal is not exactly cocircular"
    assert all(s < 0 for e, s in signs.items() if e not in diagonals)
    save("grid.obj", xy, tris)


def main() -> int:
    make_delaunay()
    make_non_delaunay()
    make_domain_with_hole()
    make_terrain()
    make_grid()
    return 0


if __name__ == "__main__":
    sys.exit(main())
