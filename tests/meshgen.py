"""Test-mesh generators. Independent of delcheck (never imports it).

Every generator returns ``(points, triangles)`` with ``points`` float64 of
shape (n, 2) (or (n, 3) for terrain) and ``triangles`` int64 (m, 3) in
counter-clockwise order (checked with the exact orientation test of
:mod:`oracle`). The PSLG generators also return their segments.

>>> pts, tris = grid(3, 3, 1.0, seed=0)
>>> pts.shape, tris.shape
((9, 2), (8, 3))
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import oracle

__all__ = [
    "ccw",
    "random_points",
    "random_delaunay",
    "triangle_delaunay",
    "scipy_delaunay",
    "perturbed",
    "flippable_edges",
    "grid",
    "jittered_grid",
    "circle_points",
    "ring_delaunay",
    "terrain",
    "l_shape",
    "square_with_hole",
    "square_with_segments",
    "sweep_triangulation",
    "write",
    "FORMATS",
]


# --------------------------------------------------------------------------
# helpers


def ccw(points, triangles) -> np.ndarray:
    """Triangles re-ordered counter-clockwise (exact test); degenerate ones raise."""
    pts = np.asarray(points, dtype=np.float64)
    tris = np.array(triangles, dtype=np.int64).reshape(-1, 3)
    for t in tris:
        o = oracle.orient(pts[t[0]], pts[t[1]], pts[t[2]])
        if o == 0:
            raise ValueError(f"degenerate triangle {t.tolist()}")
        if o < 0:
            t[1], t[2] = t[2], t[1]
    return tris


def random_points(n: int, seed: int, *, lo: float = 0.0, hi: float = 1.0) -> np.ndarray:
    rng = np.random.default_rng(seed)
    return rng.uniform(lo, hi, size=(n, 2))


def scipy_delaunay(points) -> np.ndarray:
    """scipy.spatial.Delaunay (Qhull) of the xy columns, CCW."""
    from scipy.spatial import Delaunay

    pts = np.asarray(points, dtype=np.float64)
    d = Delaunay(pts[:, :2])
    return ccw(pts[:, :2], d.simplices)


def random_delaunay(n: int, seed: int, *, lo: float = 0.0, hi: float = 1.0):
    """n uniform random points in [lo, hi)^2 and their scipy Delaunay triangulation."""
    pts = random_points(n, seed, lo=lo, hi=hi)
    return pts, scipy_delaunay(pts)


def triangle_delaunay(points, opts: str = "Q"):
    """Shewchuk's Triangle (exact predicates) Delaunay of ``points``.

    Returns Triangle's vertex array (equal to the input when there are no
    duplicates; Triangle drops duplicate vertices) and CCW triangles.
    """
    import triangle

    pts = np.asarray(points, dtype=np.float64)[:, :2]
    out = triangle.triangulate({"vertices": pts}, opts)
    verts = np.asarray(out["vertices"], dtype=np.float64)
    return verts, ccw(verts, out["triangles"])


# --------------------------------------------------------------------------
# random legal flips


def _edge_map(tris: np.ndarray) -> dict:
    m = {}
    for ti, t in enumerate(tris):
        for k in range(3):
            u, v = int(t[k]), int(t[(k + 1) % 3])
            m.setdefault((min(u, v), max(u, v)), []).append(ti)
    return m


def _flip_quad(points, tris, ti, tj, u, v):
    """For edge (u, v) between triangles ti, tj: (a, b, c, d) with t1 = (a,b,c), t2 = (b,a,d) CCW."""
    t1 = [int(x) for x in tris[ti]]
    # rotate t1 so it starts with the edge in its own direction
    for r in range(3):
        a, b, c = t1[r], t1[(r + 1) % 3], t1[(r + 2) % 3]
        if {a, b} == {u, v}:
            break
    d = [int(x) for x in tris[tj] if int(x) not in (a, b)][0]
    return a, b, c, d


def _is_flippable(points, a, b, c, d) -> bool:
    """The quad a, d, b, c (CCW) is strictly convex: both new triangles strictly CCW."""
    return oracle.orient(points[a], points[d], points[c]) > 0 and oracle.orient(points[d], points[b], points[c]) > 0


def flippable_edges(points, triangles) -> list[tuple[int, int]]:
    """Interior edges whose quad is strictly convex (exact)."""
    pts = np.asarray(points, dtype=np.float64)
    tris = np.asarray(triangles)
    out = []
    for (u, v), inc in sorted(_edge_map(tris).items()):
        if len(inc) == 2:
            a, b, c, d = _flip_quad(pts, tris, inc[0], inc[1], u, v)
            if _is_flippable(pts, a, b, c, d):
                out.append((u, v))
    return out


def perturbed(points, triangles, n_flips: int, seed: int, *, fixed=()) -> np.ndarray:
    """Apply ``n_flips`` random flips of interior edges whose quad is strictly convex.

    The result is still a valid CCW triangulation of the same point set, but
    usually not Delaunay. Edges in ``fixed`` (e.g. constraint segments) are
    never flipped. Stops early if nothing is flippable.
    """
    pts = np.asarray(points, dtype=np.float64)
    tris = np.array(triangles, dtype=np.int64).copy()
    fixed_set = {(min(int(i), int(j)), max(int(i), int(j))) for i, j in fixed}
    rng = np.random.default_rng(seed)
    emap = _edge_map(tris)
    done = 0
    attempts = 0
    while done < n_flips and attempts < 50 * n_flips + 100:
        attempts += 1
        interior = [e for e, inc in emap.items() if len(inc) == 2 and e not in fixed_set]
        if not interior:
            break
        interior.sort()
        u, v = interior[int(rng.integers(len(interior)))]
        ti, tj = emap[(u, v)]
        a, b, c, d = _flip_quad(pts, tris, ti, tj, u, v)
        if not _is_flippable(pts, a, b, c, d):
            continue
        # remove old edges' references
        for t_idx in (ti, tj):
            t = tris[t_idx]
            for k in range(3):
                x, y = int(t[k]), int(t[(k + 1) % 3])
                emap[(min(x, y), max(x, y))].remove(t_idx)
        del emap[(min(a, b), max(a, b))]
        tris[ti] = (a, d, c)
        tris[tj] = (d, b, c)
        for t_idx in (ti, tj):
            t = tris[t_idx]
            for k in range(3):
                x, y = int(t[k]), int(t[(k + 1) % 3])
                emap.setdefault((min(x, y), max(x, y)), []).append(t_idx)
        done += 1
    return tris


# --------------------------------------------------------------------------
# grids


def grid(
    nx: int, ny: int, scale: float = 1.0, seed: int = 0, *, divisor: int | None = None, rotation: float | None = None
):
    """An nx-by-ny grid of points, each cell split by a diagonal in a random direction.

    Coordinates are ``i * scale`` (or ``i / divisor`` when ``divisor`` is
    given). Even though i/10 is not exact in float64, every cell is still an
    exact axis-aligned rectangle of floats, so every diagonal is *exactly*
    cocircular (the oracle says so) while a naive float incircle test gives
    round-off noise. With ``rotation`` (radians) the grid is rotated in
    float64, which breaks exact cocircularity unpredictably: some diagonals
    become slightly non-Delaunay, some cocircular, most slightly Delaunay;
    and the rotated boundary points are no longer exactly collinear, so the
    boundary is usually not the exact convex hull any more.
    """
    rng = np.random.default_rng(seed)
    idx = np.arange(nx, dtype=np.float64)
    idy = np.arange(ny, dtype=np.float64)
    if divisor is not None:
        xs, ys = idx / divisor, idy / divisor
    else:
        xs, ys = idx * scale, idy * scale
    X, Y = np.meshgrid(xs, ys, indexing="xy")  # point (i, j) -> index j * nx + i
    pts = np.column_stack([X.ravel(), Y.ravel()])
    if rotation is not None:
        c, s = math.cos(rotation), math.sin(rotation)
        pts = np.column_stack([c * pts[:, 0] - s * pts[:, 1], s * pts[:, 0] + c * pts[:, 1]])
    tris = []
    for j in range(ny - 1):
        for i in range(nx - 1):
            p00 = j * nx + i
            p10 = p00 + 1
            p01 = p00 + nx
            p11 = p01 + 1
            if rng.integers(2):
                tris += [(p00, p10, p11), (p00, p11, p01)]
            else:
                tris += [(p00, p10, p01), (p10, p11, p01)]
    return pts, ccw(pts, tris)


def jittered_grid(nx: int, ny: int, jitter: float, seed: int, *, scale: float = 1.0):
    """Grid points moved by uniform noise of size ``jitter * scale``, scipy Delaunay."""
    rng = np.random.default_rng(seed)
    X, Y = np.meshgrid(np.arange(nx) * scale, np.arange(ny) * scale, indexing="xy")
    pts = np.column_stack([X.ravel(), Y.ravel()])
    pts = pts + rng.uniform(-jitter * scale, jitter * scale, size=pts.shape)
    return pts, scipy_delaunay(pts)


# --------------------------------------------------------------------------
# near-cocircular


def circle_points(
    n: int,
    *,
    radius: float = 1.0,
    center=(0.0, 0.0),
    seed: int | None = None,
    with_center: bool = True,
    phase: float | None = None,
) -> np.ndarray:
    """n points cos/sin on a circle (only nearly cocircular in float), plus optionally its centre."""
    if phase is None:
        phase = 0.0 if seed is None else float(np.random.default_rng(seed).uniform(0, 2 * math.pi))
    t = phase + 2 * math.pi * np.arange(n) / n
    pts = np.column_stack([center[0] + radius * np.cos(t), center[1] + radius * np.sin(t)])
    if with_center:
        pts = np.vstack([pts, np.asarray(center, dtype=np.float64)[None, :]])
    return pts


def ring_delaunay(n: int, seed: int | None = None, *, with_center: bool = True, rings: int = 1):
    """Concentric near-cocircular rings (radii 1..rings, random phases) + centre, scipy Delaunay."""
    rng = np.random.default_rng(seed)
    parts = []
    for r in range(1, rings + 1):
        parts.append(circle_points(n, radius=float(r), phase=float(rng.uniform(0, 2 * math.pi)), with_center=False))
    if with_center:
        parts.append(np.zeros((1, 2)))
    pts = np.vstack(parts)
    return pts, scipy_delaunay(pts)


# --------------------------------------------------------------------------
# terrain


def terrain(n: int, seed: int):
    """3D points with z = a smooth function of (x, y), triangulated in xy by scipy."""
    rng = np.random.default_rng(seed)
    xy = rng.uniform(0.0, 10.0, size=(n, 2))
    z = np.sin(0.7 * xy[:, 0]) * np.cos(0.5 * xy[:, 1]) + 0.05 * xy[:, 0] * xy[:, 1]
    pts = np.column_stack([xy, z])
    return pts, scipy_delaunay(xy)


# --------------------------------------------------------------------------
# non-convex domains (PSLG, Triangle's constrained Delaunay)


def _pslg(vertices, segments, holes, opts: str):
    import triangle

    data = {"vertices": np.asarray(vertices, dtype=np.float64), "segments": np.asarray(segments, dtype=np.int64)}
    if holes:
        data["holes"] = np.asarray(holes, dtype=np.float64)
    out = triangle.triangulate(data, opts)
    pts = np.asarray(out["vertices"], dtype=np.float64)
    tris = ccw(pts, out["triangles"])
    segs = np.sort(np.asarray(out["segments"], dtype=np.int64), axis=1)
    return pts, tris, segs


def l_shape(opts: str = "pq25a0.02Q"):
    """An L-shaped domain [0,2]^2 minus [1,2]^2: (points, triangles, segments)."""
    verts = [(0, 0), (2, 0), (2, 1), (1, 1), (1, 2), (0, 2)]
    segs = [(i, (i + 1) % len(verts)) for i in range(len(verts))]
    return _pslg(verts, segs, None, opts)


def square_with_hole(opts: str = "pq25a0.02Q"):
    """[0,3]^2 with a square hole [1,2]^2: (points, triangles, segments)."""
    verts = [(0, 0), (3, 0), (3, 3), (0, 3), (1, 1), (2, 1), (2, 2), (1, 2)]
    segs = [(0, 1), (1, 2), (2, 3), (3, 0), (4, 5), (5, 6), (6, 7), (7, 4)]
    return _pslg(verts, segs, [(1.5, 1.5)], opts)


def square_with_segments(seed: int, n: int = 40):
    """[0,3]^2 with n random interior points and two long interior constraint segments.

    Triangle's constrained Delaunay triangulation ('p', no Steiner points):
    (points, triangles, segments); the interior segments are usually not
    locally Delaunay.
    """
    rng = np.random.default_rng(seed)
    verts = [(0.0, 0.0), (3.0, 0.0), (3.0, 3.0), (0.0, 3.0), (0.2, 1.0), (2.8, 1.1), (0.3, 2.0), (2.7, 1.9)]
    inner = rng.uniform(0.05, 2.95, size=(n, 2))
    verts = np.vstack([np.asarray(verts), inner])
    segs = [(0, 1), (1, 2), (2, 3), (3, 0), (4, 5), (6, 7)]
    return _pslg(verts, segs, None, "pQ")


# --------------------------------------------------------------------------
# sweep


def sweep_triangulation(points) -> np.ndarray:
    """An x-sorted incremental sweep triangulation (valid, far from Delaunay).

    Points are added in lexicographic (x, y) order; each new point is joined
    to every hull edge it sees strictly. Collinear hull points stay on the
    hull. Points must be distinct and not all collinear.
    """
    pts = np.asarray(points, dtype=np.float64)[:, :2]
    order = sorted(range(len(pts)), key=lambda i: (pts[i, 0], pts[i, 1]))
    if len({(pts[i, 0], pts[i, 1]) for i in order}) != len(order):
        raise ValueError("duplicate points")
    o = lambda a, b, c: oracle.orient(pts[a], pts[b], pts[c])  # noqa: E731
    # initial collinear run
    k = 2
    while k < len(order) and o(order[0], order[1], order[k]) == 0:
        k += 1
    if k == len(order):
        raise ValueError("all points collinear")
    chain, apex = order[:k], order[k]
    tris = [(chain[i], chain[i + 1], apex) for i in range(k - 1)]
    hull = chain + [apex] if o(chain[0], chain[-1], apex) > 0 else chain[::-1] + [apex]
    for p in order[k + 1 :]:
        h = len(hull)
        vis = [o(hull[i], hull[(i + 1) % h], p) < 0 for i in range(h)]
        assert any(vis)
        # rotate so that the visible edges form hull[0..] run starting at index s
        s = next(i for i in range(h) if vis[i] and not vis[i - 1])
        hull = hull[s:] + hull[:s]
        vis = vis[s:] + vis[:s]
        nvis = sum(vis)
        assert all(vis[:nvis]) and not any(vis[nvis:])
        for i in range(nvis):
            tris.append((hull[i + 1], hull[i], p))
        hull = [hull[0], p] + hull[nvis:]
    return ccw(pts, tris)


# --------------------------------------------------------------------------
# files

FORMATS = ("obj", "ply_ascii", "ply_binary", "off")
_EXT = {"obj": ".obj", "ply_ascii": ".ply", "ply_binary": ".ply", "ply": ".ply", "off": ".off"}


def write(path, points, triangles, fmt: str) -> Path:
    """Write a triangle mesh with meshio; 2D points are padded with z = 0.

    ``fmt`` is one of ``obj``, ``ply`` / ``ply_ascii``, ``ply_binary``,
    ``off``. If ``path`` is a directory, a file ``mesh_<fmt><ext>`` is made
    in it. Returns the file path.
    """
    import meshio

    if fmt not in _EXT:
        raise ValueError(f"unknown format {fmt!r}")
    path = Path(path)
    if path.is_dir():
        path = path / f"mesh_{fmt}{_EXT[fmt]}"
    pts = np.asarray(points, dtype=np.float64)
    if pts.shape[1] == 2:
        pts = np.column_stack([pts, np.zeros(len(pts))])
    mesh = meshio.Mesh(pts, [("triangle", np.asarray(triangles, dtype=np.int64))])
    if fmt in ("ply", "ply_ascii"):
        meshio.write(path, mesh, file_format="ply", binary=False)
    elif fmt == "ply_binary":
        meshio.write(path, mesh, file_format="ply", binary=True)
    else:
        meshio.write(path, mesh, file_format=fmt)
    return path
