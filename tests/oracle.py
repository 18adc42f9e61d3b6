"""An independent, brute-force, exact Delaunay oracle for the test-suite.

It does not import delcheck and shares no code with it. Every float is turned
into an exact rational with ``Fraction(float)`` and every predicate is the
textbook determinant evaluated in ``Fraction`` arithmetic, so no answer here
depends on round-off. It is written to be obviously correct rather than fast:
meant for meshes of up to a few hundred points.

Triangles may come in either orientation; each is put in counter-clockwise
order with the exact orientation test before it is used. A triangle with three
collinear corners raises ``ValueError``: the oracle answers only for valid
triangulations (see :func:`mesh_problems`).

>>> pts = [(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0)]
>>> incircle(*pts)
0
>>> cocircular_edges(pts, [(0, 1, 2), (0, 2, 3)])
1
>>> non_delaunay_edges([(0, 0), (4, 0), (4, 1), (1, 1)], [(0, 1, 2), (0, 2, 3)])
[((0, 2), (1, 3))]
"""

from __future__ import annotations

from collections import defaultdict
from collections.abc import Iterable, Sequence
from fractions import Fraction

__all__ = [
    "exact_points",
    "orient",
    "incircle",
    "ccw_triangle",
    "interior_edges",
    "boundary_edges",
    "non_delaunay_edges",
    "cocircular_edges",
    "is_delaunay_global",
    "unused_points",
    "convex_hull_edges",
    "is_convex_hull_boundary",
    "is_delaunay",
    "mesh_problems",
    "area2",
    "hull_area2",
    "polygon_area2",
    "sign",
]


# --------------------------------------------------------------------------
# exact numbers and predicates


def _exact(p) -> tuple[Fraction, Fraction]:
    """The first two coordinates of ``p`` as exact rationals."""
    return (Fraction(float(p[0])), Fraction(float(p[1])))


def exact_points(points) -> list[tuple[Fraction, Fraction]]:
    """All points as exact ``(x, y)`` rationals (a z column is ignored)."""
    out = []
    for p in points:
        x, y = float(p[0]), float(p[1])
        if x != x or y != y or x in (float("inf"), float("-inf")) or y in (float("inf"), float("-inf")):
            raise ValueError(f"non-finite coordinate in {tuple(p)!r}")
        out.append((Fraction(x), Fraction(y)))
    return out


def _integer_points(points) -> list[tuple[int, int]]:
    """The exact points scaled by one common positive factor into integers.

    Every ``Fraction(float)`` has a power-of-two denominator; multiplying all
    coordinates by their least common denominator ``D > 0`` gives integers.
    orient is homogeneous of degree 2 and incircle of degree 4 in the
    coordinates, so their signs are unchanged by this uniform scaling; it only
    makes the brute-force loops fast (int instead of Fraction arithmetic).
    """
    P = exact_points(points)
    D = 1
    for x, y in P:
        D = max(D, x.denominator, y.denominator)  # powers of two: max == lcm
    out = []
    for x, y in P:
        X, Y = x * D, y * D
        assert X.denominator == 1 and Y.denominator == 1
        out.append((X.numerator, Y.numerator))
    return out


def sign(v) -> int:
    return (v > 0) - (v < 0)


def orient(a, b, c) -> int:
    """+1 if a, b, c turn counter-clockwise, -1 if clockwise, 0 if collinear."""
    a, b, c = _exact(a), _exact(b), _exact(c)
    return _orient(a, b, c)


def _orient(a, b, c) -> int:
    return sign((b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]))


def incircle(a, b, c, d) -> int:
    """Sign of the in-circle determinant.

    +1 iff d is strictly inside the circle through a, b, c when a, b, c are
    counter-clockwise (for clockwise a, b, c the sign is reversed); 0 iff the
    four points are cocircular (or a, b, c are collinear and d on their line).
    """
    return _incircle(_exact(a), _exact(b), _exact(c), _exact(d))


def _incircle(a, b, c, d) -> int:
    adx, ady = a[0] - d[0], a[1] - d[1]
    bdx, bdy = b[0] - d[0], b[1] - d[1]
    cdx, cdy = c[0] - d[0], c[1] - d[1]
    alift = adx * adx + ady * ady
    blift = bdx * bdx + bdy * bdy
    clift = cdx * cdx + cdy * cdy
    det = alift * (bdx * cdy - bdy * cdx) - blift * (adx * cdy - ady * cdx) + clift * (adx * bdy - ady * bdx)
    return sign(det)


# --------------------------------------------------------------------------
# combinatorics


def _triangles(triangles) -> list[tuple[int, int, int]]:
    return [(int(t[0]), int(t[1]), int(t[2])) for t in triangles]


def ccw_triangle(P, t) -> tuple[int, int, int]:
    """Triangle ``t`` (indices into exact points ``P``) in CCW order."""
    a, b, c = t
    o = _orient(P[a], P[b], P[c])
    if o == 0:
        raise ValueError(f"degenerate (collinear) triangle {t}")
    return (a, b, c) if o > 0 else (a, c, b)


def _edge_map(tris) -> dict[tuple[int, int], list[tuple[int, int]]]:
    """Undirected edge (i<j) -> list of (triangle index, opposite vertex)."""
    edges: dict[tuple[int, int], list[tuple[int, int]]] = defaultdict(list)
    for ti, (a, b, c) in enumerate(tris):
        for u, v, w in ((a, b, c), (b, c, a), (c, a, b)):
            edges[(min(u, v), max(u, v))].append((ti, w))
    return edges


def interior_edges(triangles) -> list[tuple[int, int]]:
    """Sorted edges (i<j) shared by exactly two triangles."""
    return sorted(e for e, inc in _edge_map(_triangles(triangles)).items() if len(inc) == 2)


def boundary_edges(triangles) -> list[tuple[int, int]]:
    """Sorted edges (i<j) used by exactly one triangle."""
    return sorted(e for e, inc in _edge_map(_triangles(triangles)).items() if len(inc) == 1)


def _local_tests(points, triangles, fixed):
    """Yield (edge, (k, l), incircle sign) for every interior non-fixed edge.

    The sign is the larger of "l in the circumcircle of the triangle holding
    k" and "k in the circumcircle of the triangle holding l" (for a valid
    mesh both are equal).
    """
    P = _integer_points(points)
    tris = [ccw_triangle(P, t) for t in _triangles(triangles)]
    fixed_set = {(min(int(i), int(j)), max(int(i), int(j))) for i, j in (() if fixed is None else fixed)}
    for e, inc in sorted(_edge_map(tris).items()):
        if len(inc) != 2 or e in fixed_set:
            continue
        (t1, k), (t2, l) = inc
        a, b, c = tris[t1]
        s1 = _incircle(P[a], P[b], P[c], P[l])
        a, b, c = tris[t2]
        s2 = _incircle(P[a], P[b], P[c], P[k])
        yield e, (min(k, l), max(k, l)), max(s1, s2)


def non_delaunay_edges(points, triangles, fixed: Iterable[Sequence[int]] | None = None):
    """Sorted ``[((i, j), (k, l)), ...]`` of interior edges that are not locally Delaunay.

    An interior edge (i, j), i < j, shared by two triangles with opposite
    vertices k and l (reported sorted) is not locally Delaunay when the
    opposite vertex of one triangle is strictly inside the circumcircle of
    the other. Edges in ``fixed`` (constraints) are skipped.
    """
    return [(e, kl) for e, kl, s in _local_tests(points, triangles, fixed) if s > 0]


def cocircular_edges(points, triangles, fixed: Iterable[Sequence[int]] | None = None) -> int:
    """Number of interior (non-fixed) edges whose four points are exactly cocircular."""
    return sum(1 for _e, _kl, s in _local_tests(points, triangles, fixed) if s == 0)


def unused_points(points, triangles) -> list[int]:
    """Sorted indices of the points that no triangle uses."""
    used = {v for t in _triangles(triangles) for v in t}
    return [i for i in range(len(points)) if i not in used]


def is_delaunay_global(points, triangles) -> bool:
    """Empty-circle property by brute force over ALL points (O(m * n)).

    True iff no point of ``points`` (used or not) is strictly inside the
    circumcircle of any triangle. It says nothing about unused points that
    are outside every circumcircle or about the boundary: see :func:`is_delaunay`.
    """
    P = _integer_points(points)
    for t in _triangles(triangles):
        a, b, c = ccw_triangle(P, t)
        pa, pb, pc = P[a], P[b], P[c]
        for d in P:
            if _incircle(pa, pb, pc, d) > 0:
                return False
    return True


# --------------------------------------------------------------------------
# convex hull


def _between(p, q, r) -> bool:
    """r is strictly inside segment pq, given that p, q, r are collinear."""
    if r == p or r == q:
        return False
    return (min(p[0], q[0]) <= r[0] <= max(p[0], q[0])) and (min(p[1], q[1]) <= r[1] <= max(p[1], q[1]))


def _dot(p, q, r) -> Fraction:
    """(q - p) . (r - p)."""
    return (q[0] - p[0]) * (r[0] - p[0]) + (q[1] - p[1]) * (r[1] - p[1])


def convex_hull_edges(points) -> set[frozenset]:
    """Edges of the exact convex hull as ``frozenset({(x1, y1), (x2, y2)})``.

    Every point lying on the hull boundary is a vertex of the hull polygon (so
    collinear points split hull edges); duplicates count once. Computed by
    gift wrapping in exact arithmetic, and every edge is then checked by
    brute force: all points on its closed left side and none strictly
    inside it. Raises ``ValueError`` if all points are collinear.
    """
    P = sorted(set(exact_points(points)))
    if len(P) < 3 or all(_orient(P[0], P[1], r) == 0 for r in P):
        raise ValueError("all points are collinear: no 2D convex hull")
    start = min(P, key=lambda p: (p[1], p[0]))  # lowest, then leftmost: a hull vertex
    edges: set[frozenset] = set()
    p, prev = start, None
    for _ in range(len(P) + 1):
        q = None
        for r in P:
            if r == p:
                continue
            if prev is not None and _orient(prev, p, r) == 0 and _dot(p, prev, r) > 0:
                # r is on the ray from p back through prev: already on the hull,
                # and leaving it out makes "more clockwise" a total order.
                continue
            if q is None:
                q = r
                continue
            o = _orient(p, q, r)
            if o < 0 or (o == 0 and _between(p, q, r)):
                q = r
        # brute-force certificate of this edge
        for r in P:
            o = _orient(p, q, r)
            assert o >= 0, ("point right of hull edge", p, q, r)
            assert not (o == 0 and _between(p, q, r)), ("point inside hull edge", p, q, r)
        edges.add(frozenset((p, q)))
        p, prev = q, p
        if p == start:
            break
    else:  # pragma: no cover - would be an oracle bug
        raise AssertionError("gift wrapping did not close")
    return edges


def is_convex_hull_boundary(points, triangles) -> bool:
    """Boundary edges of the mesh == edges of the exact convex hull of ALL points.

    Compared by coordinates; hull points collinear with a hull edge must be
    mesh vertices splitting that edge. Each boundary edge must occur once.
    """
    P = exact_points(points)
    bnd = boundary_edges(triangles)
    bset = {frozenset((P[i], P[j])) for i, j in bnd}
    if len(bset) != len(bnd):
        return False
    return bset == convex_hull_edges(points)


def is_delaunay(points, triangles) -> bool:
    """Is this (a) Delaunay triangulation of its point set?

    All points used, boundary == convex hull, every interior edge locally
    Delaunay. For a valid triangulation this is equivalent to
    ``not unused_points(...) and is_convex_hull_boundary(...) and
    is_delaunay_global(...)`` (the Delaunay lemma); tests check that too.
    """
    return (
        not unused_points(points, triangles)
        and is_convex_hull_boundary(points, triangles)
        and not non_delaunay_edges(points, triangles)
    )


# --------------------------------------------------------------------------
# validity and areas (for checking the generators)


def area2(points, triangles) -> Fraction:
    """Twice the total signed area of the triangles, exactly, as given (no reorientation)."""
    P = exact_points(points)
    total = Fraction(0)
    for a, b, c in _triangles(triangles):
        pa, pb, pc = P[a], P[b], P[c]
        total += (pb[0] - pa[0]) * (pc[1] - pa[1]) - (pb[1] - pa[1]) * (pc[0] - pa[0])
    return total


def polygon_area2(polygon) -> Fraction:
    """Twice the signed area of a polygon given as a vertex list (shoelace)."""
    P = exact_points(polygon)
    n = len(P)
    return sum((P[i][0] * P[(i + 1) % n][1] - P[(i + 1) % n][0] * P[i][1] for i in range(n)), Fraction(0))


def hull_area2(points) -> Fraction:
    """Twice the area of the exact convex hull, from its edges."""
    edges = convex_hull_edges(points)
    # order the hull edges into a CCW cycle
    adj = defaultdict(list)
    for e in edges:
        p, q = tuple(e)
        adj[p].append(q)
        adj[q].append(p)
    start = min(adj)
    cycle = [start]
    prev, cur = None, start
    while True:
        nxt = [v for v in adj[cur] if v != prev][0] if prev is not None else adj[cur][0]
        if nxt == start:
            break
        cycle.append(nxt)
        prev, cur = cur, nxt
    a = sum(
        (
            cycle[i][0] * cycle[(i + 1) % len(cycle)][1] - cycle[(i + 1) % len(cycle)][0] * cycle[i][1]
            for i in range(len(cycle))
        ),
        Fraction(0),
    )
    return abs(a)


def mesh_problems(points, triangles) -> list[str]:
    """Reasons why ``triangles`` is not a valid CCW edge- and vertex-manifold mesh.

    Checks: indices in range, three distinct corners, strictly CCW as given,
    every directed edge once (consistent orientation), every undirected edge
    in at most two triangles, and each vertex's triangles form one fan
    (connected through shared edges). Coverage is checked separately with
    areas. Empty list means valid.
    """
    n = len(points)
    P = exact_points(points)
    tris = _triangles(triangles)
    problems: list[str] = []
    directed: dict[tuple[int, int], int] = {}
    for ti, t in enumerate(tris):
        if any(v < 0 or v >= n for v in t):
            problems.append(f"triangle {ti} {t}: index out of range")
            continue
        if len(set(t)) != 3:
            problems.append(f"triangle {ti} {t}: repeated vertex")
            continue
        if _orient(P[t[0]], P[t[1]], P[t[2]]) <= 0:
            problems.append(f"triangle {ti} {t}: not strictly CCW")
        for u, v in ((t[0], t[1]), (t[1], t[2]), (t[2], t[0])):
            if (u, v) in directed:
                problems.append(f"directed edge {(u, v)} in triangles {directed[(u, v)]} and {ti}")
            directed[(u, v)] = ti
    if problems:
        return problems
    for e, inc in _edge_map(tris).items():
        if len(inc) > 2:
            problems.append(f"edge {e} in {len(inc)} triangles")
    # vertex manifoldness: triangles around v connected via edges containing v
    around: dict[int, list[int]] = defaultdict(list)
    for ti, t in enumerate(tris):
        for v in t:
            around[v].append(ti)
    for v, tl in around.items():
        # union-find over the fan
        parent = {t: t for t in tl}

        def find(x, parent=parent):
            while parent[x] != x:
                parent[x] = parent[parent[x]]
                x = parent[x]
            return x

        by_edge: dict[int, list[int]] = defaultdict(list)
        for ti in tl:
            for w in tris[ti]:
                if w != v:
                    by_edge[w].append(ti)
        for group in by_edge.values():
            for t2 in group[1:]:
                parent[find(t2)] = find(group[0])
        if len({find(t) for t in tl}) != 1:
            problems.append(f"vertex {v} is non-manifold (its triangles form several fans)")
    return problems


# --------------------------------------------------------------------------
# triangle quality, by brute force


def angle_cos2(P, apex: int, b: int, c: int) -> tuple[int, Fraction]:
    """The angle at ``apex`` of ``(apex, b, c)``: the sign of its cosine and its squared cosine, exact."""
    (ax, ay), (bx, by), (cx, cy) = P[apex], P[b], P[c]
    dot = (bx - ax) * (cx - ax) + (by - ay) * (cy - ay)
    lengths = ((bx - ax) ** 2 + (by - ay) ** 2) * ((cx - ax) ** 2 + (cy - ay) ** 2)
    return sign(dot), dot * dot / lengths


def radius_edge_ratio_sq(P, t) -> Fraction:
    """(circumradius / shortest edge)**2 of triangle ``t``, exact: R**2 = a**2 b**2 c**2 / (16 area**2)."""
    i, j, k = t
    (ax, ay), (bx, by), (cx, cy) = P[i], P[j], P[k]
    sq = [(bx - cx) ** 2 + (by - cy) ** 2, (ax - cx) ** 2 + (ay - cy) ** 2, (ax - bx) ** 2 + (ay - by) ** 2]
    area2 = (bx - ax) * (cy - ay) - (by - ay) * (cx - ax)  # twice the signed area
    r_sq = sq[0] * sq[1] * sq[2] / (4 * area2 * area2)
    return r_sq / min(sq)
