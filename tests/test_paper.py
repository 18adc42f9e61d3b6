"""The seed paper's method (delcheck.paper) against a literal, brute-force transcription.

``ref_star`` below follows Algorithms 1 and 2 line by line, for each reading of
the radius, of step 2 and of the hull rule, in exact rational
arithmetic, with the paper's own formulas (midpoints and distances, not the
dot-product identity delcheck.paper evaluates), and the readings documented
in docs/paper.md. The vectorised, filtered implementation must agree with it
exactly, and the method's known relation to the exact test (every edge the
exact test rejects is flagged: no false negatives) must hold.
"""

from __future__ import annotations

import math
from functools import cmp_to_key

import meshgen
import numpy as np
import oracle
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from delcheck import paper
from delcheck.check import verify
from delcheck.paper import HULL, RADII, STEP2, paper_star, paper_stars, verify_paper

# --------------------------------------------------------------------------
# the literal reference


def _d2(a, b):
    return (a[0] - b[0]) ** 2 + (a[1] - b[1]) ** 2


def _ccw_sorted(P, p, ids):
    def half(k):
        dx, dy = P[k][0] - P[p][0], P[k][1] - P[p][1]
        return 0 if (dy > 0 or (dy == 0 and dx > 0)) else 1

    def cmp(a, b):
        if half(a) != half(b):
            return half(a) - half(b)
        return -oracle.sign(oracle.orient(P[p], P[a], P[b]))

    return sorted(ids, key=cmp_to_key(cmp))


def ref_hull_points(P, ids):
    """Points on the boundary of the convex hull, brute force: on some supporting line.

    A line through two points with every point on one closed side supports the
    hull; every point of S on it is on the hull's boundary, and every boundary
    point is on such a line through two hull corners.
    """
    on = set()
    for a in ids:
        for b in ids:
            if a == b:
                continue
            sides = []
            for x in ids:
                sides.append(oracle.sign(oracle.orient(P[a], P[b], P[x])))
                if sides[-1] < 0:
                    break
            else:
                on |= {x for x, sd in zip(ids, sides) if sd == 0}
    return on


def ref_star(points, p, radius="printed", active=None, step2="gabriel", hull="tested", on_hull=None):
    """Algorithms 1 and 2, literally, in Fractions: (S', after step 2 ccw, after step 3, S_t)."""
    P = oracle.exact_points(points)
    ids = list(range(len(P))) if active is None else [int(a) for a in active]
    # Algorithm 1 steps 1-2 (lowest id on a tie)
    ymin = min(ids, key=lambda k: (P[k][1], k))
    ymax = max(ids, key=lambda k: (P[k][1], -k))
    # step 4: r = max(|ymin - Sp|, |ymax - Sp|) / 2, compared squared
    far2 = max(_d2(P[ymin], P[p]), _d2(P[ymax], P[p]))
    if radius == "printed":
        r2 = far2 / 4
    elif radius == "prose":
        r2 = far2
    else:
        r2 = None
    # step 5
    S1 = [i for i in ids if i != p and (r2 is None or _d2(P[p], P[i]) <= r2)]

    def mid(k):
        return ((P[p][0] + P[k][0]) / 2, (P[p][1] + P[k][1]) / 2)

    kept = []
    for i in S1:
        if step2 == "gabriel":
            # keep S'_i when for every other j, |S'_j - M_i| >= |S_p - M_i|, M_i the midpoint of S_p and S'_i
            ok = all(_d2(P[j], mid(i)) >= _d2(P[p], mid(i)) for j in S1 if j != i)
        else:
            # as printed: |S'_i - S'_j| >= |S_p - S'_j| for all j != i, S'_j the midpoint of S_p and the j-th point
            ok = all(_d2(P[i], mid(j)) >= _d2(P[p], mid(j)) for j in S1 if j != i)
        if ok:
            kept.append(i)
    kept = _ccw_sorted(P, p, kept)
    # step 3: remove S_k when |S_m - S_{k-1}| <= r or |S_m - S_{k+1}| <= r (cyclic, snapshot)
    St = []
    k = len(kept)
    for idx, s in enumerate(kept):
        M = ((P[p][0] + P[s][0]) / 2, (P[p][1] + P[s][1]) / 2)
        rr = _d2(P[p], M)
        nbs = {kept[idx - 1], kept[(idx + 1) % k]} - {s} if k >= 2 else set()
        if not any(_d2(M, P[nb]) <= rr for nb in nbs):
            St.append(s)
    after3 = list(St)
    if hull == "excluded":
        on_hull = ref_hull_points(P, ids) if on_hull is None else on_hull
        St = [] if p in on_hull else [s for s in St if s not in on_hull]
    return sorted(S1), kept, after3, St


def ref_flagged(points, triangles, radius="printed", step2="gabriel", hull="tested"):
    tris = [tuple(int(v) for v in t) for t in triangles]
    used = sorted({v for t in tris for v in t})
    on_hull = ref_hull_points(oracle.exact_points(points), list(range(len(points)))) if hull == "excluded" else None
    returned = set()
    for v in used:
        for w in ref_star(points, v, radius, step2=step2, hull=hull, on_hull=on_hull)[3]:
            returned.add((min(v, w), max(v, w)))
    edges = set(oracle.interior_edges(tris)) | set(oracle.boundary_edges(tris))
    if hull == "excluded":  # an edge at a hull point is not tested
        edges = {e for e in edges if e[0] not in on_hull and e[1] not in on_hull}
    return sorted(e for e in edges if e not in returned)


def flagged(report):
    return [tuple(e["edge"]) for e in report.non_delaunay_edges]


def _check_star(points, p, radius, step2="gabriel", hull="tested", on_hull=None):
    s = paper_star(points, p, radius=radius, step2=step2, hull=hull)
    S1, kept, after3, St = ref_star(points, p, radius, step2=step2, hull=hull, on_hull=on_hull)
    assert s.candidates.tolist() == S1
    assert s.after_step2.tolist() == kept
    assert s.after_step3.tolist() == after3
    assert s.star.tolist() == St


# --------------------------------------------------------------------------
# agreement with the reference


@pytest.mark.parametrize("radius", RADII)
@pytest.mark.parametrize("seed", range(4))
def test_random_delaunay_matches_reference(seed, radius):
    pts, tris = meshgen.random_delaunay(30, seed)
    assert flagged(verify_paper(pts, tris, radius=radius)) == ref_flagged(pts, tris, radius)


@pytest.mark.parametrize("radius", RADII)
def test_grid_ties_match_reference(radius):
    # Integer grid: many points exactly on diametral circles (step 2's >=, step 3's <=)
    # and exact ties in the radius test.
    pts, tris = meshgen.grid(6, 5, 1.0, seed=3)
    assert flagged(verify_paper(pts, tris, radius=radius)) == ref_flagged(pts, tris, radius)
    for p in range(len(pts)):
        _check_star(pts, p, radius)


@pytest.mark.parametrize("step2", STEP2)
def test_decimal_grid_matches_reference(step2):
    # i/10 is inexact in float64, yet each cell is an exact rectangle of floats.
    pts, tris = meshgen.grid(5, 5, seed=1, divisor=10)
    assert flagged(verify_paper(pts, tris, radius="prose", step2=step2)) == ref_flagged(pts, tris, "prose", step2)


@settings(max_examples=25)
@given(seed=st.integers(0, 10**6), n=st.integers(5, 35), flips=st.integers(0, 15), radius=st.sampled_from(RADII))
def test_perturbed_matches_reference(seed, n, flips, radius):
    pts, tris = meshgen.random_delaunay(n, seed)
    tris = meshgen.perturbed(pts, tris, flips, seed)
    assert flagged(verify_paper(pts, tris, radius=radius)) == ref_flagged(pts, tris, radius)


@settings(max_examples=20)
@given(seed=st.integers(0, 10**6), n=st.integers(4, 30))
def test_stars_match_reference_on_snapped_points(seed, n):
    # Points on a coarse lattice: collinear runs, right angles, equal distances.
    rng = np.random.default_rng(seed)
    pts = np.unique(rng.integers(0, 6, size=(n, 2)).astype(np.float64), axis=0)
    for p in range(len(pts)):
        for radius in RADII:
            _check_star(pts, p, radius)


def test_paper_stars_is_paper_star_for_each_vertex():
    pts, _ = meshgen.random_delaunay(25, 7)
    many = paper_stars(pts, [0, 3, 9])
    assert sorted(many) == [0, 3, 9]
    for v, s in many.items():
        one = paper_star(pts, v)
        assert s.star.tolist() == one.star.tolist() and s.candidates.tolist() == one.candidates.tolist()


STEP2_HULL = [(s2, h) for s2 in STEP2 for h in HULL]


@pytest.mark.parametrize("step2, hull", STEP2_HULL)
@pytest.mark.parametrize("seed", range(3))
def test_step2_and_hull_readings_match_reference(seed, step2, hull):
    pts, tris = meshgen.random_delaunay(25, 20 + seed)
    tris = meshgen.perturbed(pts, tris, 3, seed)
    for radius in ("printed", "all"):
        got = flagged(verify_paper(pts, tris, radius=radius, step2=step2, hull=hull))
        assert got == ref_flagged(pts, tris, radius, step2, hull)


@pytest.mark.parametrize("step2", STEP2)
def test_printed_step2_grid_ties_match_reference(step2):
    # On the integer grid many candidates lie exactly on midpoint circles: the printed ">=" keeps them.
    pts, tris = meshgen.grid(5, 5, 1.0, seed=3)
    assert flagged(verify_paper(pts, tris, radius="prose", step2=step2)) == ref_flagged(pts, tris, "prose", step2)
    on_hull = ref_hull_points(oracle.exact_points(pts), list(range(len(pts))))
    for p in range(len(pts)):
        _check_star(pts, p, "all", step2, "excluded", on_hull)


@settings(max_examples=15, deadline=None)
@given(
    seed=st.integers(0, 10**6),
    n=st.integers(4, 24),
    step2=st.sampled_from(STEP2),
    hull=st.sampled_from(HULL),
    radius=st.sampled_from(RADII),
)
def test_readings_on_snapped_points_match_reference(seed, n, step2, hull, radius):
    # A coarse lattice: collinear hull sides, right angles, equal distances.
    rng = np.random.default_rng(seed)
    pts = np.unique(rng.integers(0, 6, size=(n, 2)).astype(np.float64), axis=0)
    on_hull = ref_hull_points(oracle.exact_points(pts), list(range(len(pts))))
    assert set(np.flatnonzero(paper._hull_points(pts, np.arange(len(pts)))).tolist()) == on_hull
    for p in range(len(pts)):
        _check_star(pts, p, radius, step2, hull, on_hull)


@pytest.mark.parametrize(
    "pts",
    [
        [[0.0, 0.0], [1.0, 1.0], [2.0, 2.0], [3.0, 3.0]],  # all collinear: every point on the hull
        [[0.0, 0.0], [2.0, 0.0], [1.0, 0.0], [1.0, 1.0], [1.0, 0.5]],  # a point on a hull edge, one inside
        [[0.0, 0.0], [0.1, 0.0], [0.3, 0.0], [0.3, 0.1], [0.0, 0.3], [0.1, 0.1]],  # inexact decimals on the sides
    ],
)
def test_hull_points_match_reference(pts):
    pts = np.array(pts)
    got = set(np.flatnonzero(paper._hull_points(pts, np.arange(len(pts)))).tolist())
    assert got == ref_hull_points(oracle.exact_points(pts), list(range(len(pts))))


def test_printed_step2_drops_the_nearest_neighbour():
    # The nearest point of S_p is always a Delaunay edge; under the printed
    # reading a far candidate's big midpoint circle swallows it.
    pts = np.array([[0.0, 0.0], [1.0, 0.2], [6.0, 1.0], [0.5, -5.0], [-4.0, 3.0]])
    s = paper_star(pts, 0, radius="all", step2="printed")
    assert 1 in paper_star(pts, 0, radius="all").after_step2.tolist()
    assert 1 not in s.after_step2.tolist()
    assert s.after_step2.tolist() == ref_star(pts, 0, "all", step2="printed")[1]


def test_hull_rule_removes_exactly_the_edges_at_hull_points():
    pts, tris = meshgen.random_delaunay(40, 8)
    tris = meshgen.perturbed(pts, tris, 6, 8)
    full = set(flagged(verify_paper(pts, tris)))
    r = verify_paper(pts, tris, hull="excluded")
    on_hull = ref_hull_points(oracle.exact_points(pts), list(range(len(pts))))
    assert set(flagged(r)) == {e for e in full if e[0] not in on_hull and e[1] not in on_hull}
    f = next(f for f in r.findings if f.code == "paper_hull_rule")
    edges = set(oracle.interior_edges(tris)) | set(oracle.boundary_edges(tris))
    assert f.count == sum(1 for e in edges if e[0] in on_hull or e[1] in on_hull)
    assert set(f.vertices) == on_hull and r.findings[-1].code == "method_paper"
    assert "step 2 'gabriel', hull 'excluded'" in r.findings[-1].message


def ref_neighbour_step(points, triangles, p, radius="printed", step2="gabriel"):
    """Section 4 read as in docs/paper.md, from the reference stars: (removed, corrected)."""
    tris = [tuple(int(v) for v in t) for t in triangles]
    mesh = set(oracle.interior_edges(tris)) | set(oracle.boundary_edges(tris))
    own = ref_star(points, p, radius, step2=step2)[3]
    found = {(min(p, w), max(p, w)) for w in own}
    for w in own:
        found |= {(min(w, x), max(w, x)) for x in ref_star(points, w, radius, step2=step2)[3]}
    removed = sorted(e for e in mesh if p in e and e not in {(min(p, w), max(p, w)) for w in own})
    return removed, sorted(found - mesh)


@pytest.mark.parametrize("step2", STEP2)
@pytest.mark.parametrize("seed", range(3))
def test_neighbour_step_matches_reference(seed, step2):
    pts, tris = meshgen.random_delaunay(25, 30 + seed)
    tris = meshgen.perturbed(pts, tris, 4, seed)
    for p in (0, 7, 13):
        step = paper.neighbour_step(pts, tris, p, radius="prose", step2=step2)
        assert (step.removed, step.corrected) == ref_neighbour_step(pts, tris, p, "prose", step2)
        assert sorted(step.stars) == sorted(step.neighbours.tolist()) == sorted(step.star.star.tolist())


def test_neighbour_step_finds_the_flip_of_a_forced_edge():
    # Two triangles over a long diagonal of a kite: the diagonal is removed at
    # S_p = 0, and the neighbours' getStar return the other diagonal, the exact
    # test's repair of it.
    kite = np.array([[0.0, 0.0], [4.0, -1.0], [8.0, 0.0], [4.0, 1.0]])
    tris = np.array([[0, 1, 2], [0, 2, 3]])
    step = paper.neighbour_step(kite, tris, 0, radius="all")
    assert step.removed == [(0, 2)] == [tuple(e["edge"]) for e in verify(kite, tris).non_delaunay_edges]
    assert step.corrected == [(1, 3)]
    assert verify(kite, np.array([[0, 1, 3], [1, 2, 3]])).delaunay


def test_nearest_first_pruning_does_not_change_results(monkeypatch):
    pts, tris = meshgen.random_delaunay(80, 11)
    for step2 in STEP2:
        before = flagged(verify_paper(pts, tris, step2=step2))
        monkeypatch.setattr(paper, "_PHASE_ONE", 1)
        assert flagged(verify_paper(pts, tris, step2=step2)) == before
        monkeypatch.setattr(paper, "_PHASE_ONE", 10**6)
        assert flagged(verify_paper(pts, tris, step2=step2)) == before
        monkeypatch.setattr(paper, "_PHASE_ONE", 12)


# --------------------------------------------------------------------------
# what the method decides


@settings(max_examples=25)
@given(seed=st.integers(0, 10**6), n=st.integers(5, 60), flips=st.integers(0, 30), radius=st.sampled_from(RADII))
def test_no_false_negatives(seed, n, flips, radius):
    # A non-locally-Delaunay edge has an opposite angle > 90 degrees: not Gabriel.
    pts, tris = meshgen.random_delaunay(n, seed)
    tris = meshgen.perturbed(pts, tris, flips, seed)
    exact = {e for e, _ in oracle.non_delaunay_edges(pts, tris)}
    assert exact <= set(flagged(verify_paper(pts, tris, radius=radius)))


def test_gabriel_edges_are_exactly_the_accepted_ones_without_radius():
    # radius="all", general position: accepted <=> Gabriel (no point in the closed
    # diametral disc other than the endpoints; step 3 never fires without ties).
    pts, tris = meshgen.random_delaunay(40, 5)
    P = oracle.exact_points(pts)
    rows = flagged(verify_paper(pts, tris, radius="all"))
    for a, b in set(oracle.interior_edges(tris)) | set(oracle.boundary_edges(tris)):
        M = ((P[a][0] + P[b][0]) / 2, (P[a][1] + P[b][1]) / 2)
        gabriel = all(_d2(P[j], M) > _d2(P[a], M) for j in range(len(P)) if j not in (a, b))
        assert ((a, b) in rows) == (not gabriel)


def test_obtuse_delaunay_edge_is_a_false_positive():
    # A Delaunay quad whose shared edge faces a 120 degree angle: exact says
    # Delaunay, the paper's (Gabriel) test flags it.
    h = math.sqrt(3) / 6  # angle at (0.5, h) is 2*atan(0.5/h) = 120 degrees
    pts = np.array([[0.0, 0.0], [1.0, 0.0], [0.5, h], [0.5, -1.0]])
    tris = np.array([[0, 1, 2], [0, 3, 1]])
    assert verify(pts, tris).delaunay
    r = verify_paper(pts, tris, radius="all")
    assert [0, 1] in [e["edge"] for e in r.non_delaunay_edges]
    row = next(e for e in r.non_delaunay_edges if e["edge"] == [0, 1])
    assert row["opposite"] == [2, 3] and row["angle_excess_deg"] < 0


def test_boundary_edge_can_be_flagged():
    # The hull edge (0, 1) faces an obtuse angle at 2: flagged, though the
    # exact test never rejects a boundary edge.
    pts = np.array([[0.0, 0.0], [4.0, 0.0], [2.0, 0.5], [2.0, 5.0]])
    tris = np.array([[0, 1, 2], [0, 2, 3], [1, 3, 2]])
    exact = verify(pts, tris)
    r = verify_paper(pts, tris, radius="all")
    row = next(e for e in r.non_delaunay_edges if e["edge"] == [0, 1])
    assert row["opposite"] == [2]
    assert row["angle_excess_deg"] == pytest.approx(2 * math.degrees(math.atan(4.0)) - 180.0)
    assert "paper_boundary_edges" in [f.code for f in r.findings]
    assert [0, 1] not in [e["edge"] for e in exact.non_delaunay_edges]


def test_printed_radius_loses_long_edges():
    # A wide, flat point set: r >= a quarter of the y extent only, so long
    # horizontal edges fall outside S' for both endpoints.
    pts = np.array([[0.0, 0.0], [10.0, 0.0], [20.0, 0.0], [5.0, 1.0], [15.0, 1.0]])
    tris = meshgen.scipy_delaunay(pts)
    printed = set(flagged(verify_paper(pts, tris)))
    allr = set(flagged(verify_paper(pts, tris, radius="all")))
    assert allr < printed
    s = paper_star(pts, 0)
    assert s.radius == pytest.approx(math.hypot(5, 1) / 2) and s.candidates.tolist() == []


def test_square_readings():
    square = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])
    tris = np.array([[0, 1, 2], [0, 2, 3]])
    assert len(verify_paper(square, tris).non_delaunay_edges) == 5  # S' is empty
    assert flagged(verify_paper(square, tris, radius="prose")) == [(0, 2)]  # step 3's "<="
    s = paper_star(square, 0, radius="prose")
    assert s.after_step2.tolist() == [1, 2, 3] and s.star.tolist() == [1, 3]


# --------------------------------------------------------------------------
# exactness


def test_radius_membership_is_exact():
    # A point at exactly r (= half the distance to y_max) is in S' ("<="), one ulp
    # further is not; both are exact in float64 only by luck of the test design.
    pts = np.array([[0.0, 0.0], [0.0, 4.0], [2.0, 0.0], [0.0, -1.0], [np.nextafter(2.0, 3.0), 0.1]])
    s = paper_star(pts, 0)
    assert 2 in s.candidates.tolist()
    pts2 = pts.copy()
    pts2[2, 0] = np.nextafter(2.0, 3.0)
    assert 2 not in paper_star(pts2, 0).candidates.tolist()


def test_tiny_and_huge_coordinates():
    pts, tris = meshgen.random_delaunay(25, 3)
    tris = meshgen.perturbed(pts, tris, 3, 3)
    for readings in ({}, {"step2": "printed", "hull": "excluded"}):
        base = flagged(verify_paper(pts, tris, **readings))
        for scale in (2.0**-1000, 2.0**900):
            assert flagged(verify_paper(pts * scale, tris, **readings)) == base


# --------------------------------------------------------------------------
# the report contract


def test_report_has_the_contract_of_verify(kite):
    pts, tris = kite
    r, x = verify_paper(pts, tris), verify(pts, tris)
    assert sorted(r.to_dict()) == sorted(x.to_dict())
    assert r.mode == "delaunay" and r.valid and not r.delaunay and r.exit_code == 1
    assert r.interior_edges == x.interior_edges == 1
    assert r.findings[-1].code == "method_paper" and r.findings[-1].severity == "info"
    for row in r.non_delaunay_edges:
        assert sorted(row) == ["angle_excess_deg", "edge", "location", "opposite"]
        assert row["edge"][0] < row["edge"][1]
    edges = [row["edge"] for row in r.non_delaunay_edges]
    assert edges == sorted(edges)
    kd = next(row for row in r.non_delaunay_edges if row["edge"] == [0, 2])
    xd = x.non_delaunay_edges[0]
    assert kd["opposite"] == xd["opposite"] and kd["location"] == xd["location"]
    assert kd["angle_excess_deg"] == pytest.approx(xd["angle_excess_deg"])


def test_delaunay_verdict_and_exit_code_zero():
    # A Delaunay triangulation whose edges are all Gabriel: accepted by both.
    pts = np.array([[0.0, 0.0], [2.0, 0.0], [1.0, 3.0], [1.0, -3.0]])
    tris = np.array([[0, 1, 2], [0, 3, 1]])
    for radius in ("prose", "all"):
        r = verify_paper(pts, tris, radius=radius)
        assert r.delaunay and r.exit_code == 0 and r.non_delaunay_edges == []


def test_invalid_input_exit_code_3_validity_findings_first():
    pts = np.array([[0.0, 0.0], [1.0, 0.0], [2.0, 0.0]])
    r = verify_paper(pts, np.array([[0, 1, 2]]))
    assert not r.valid and r.exit_code == 3
    codes = [f.code for f in r.findings]
    assert codes[0] == "zero_area_triangles" and codes[-1] == "method_paper"


def test_unused_points_and_hull_warnings_like_verify():
    pts, tris = meshgen.random_delaunay(20, 2)
    extra = np.vstack([pts, [[0.5, 0.5 + 1e-3]]])
    r = verify_paper(extra, tris)
    assert r.unused_points == [20] and not r.delaunay and r.exit_code == 1
    assert "unused_points" in [f.code for f in r.findings]
    x = verify(extra, tris)
    assert r.unused_points == x.unused_points and r.boundary_is_convex_hull == x.boundary_is_convex_hull


def test_merge_duplicates():
    pts = np.array([[0.0, 0.0], [2.0, 0.0], [1.0, 1.6], [1.0, -1.6], [2.0, 0.0]])
    tris = np.array([[0, 1, 2], [0, 3, 4]])
    assert verify_paper(pts, tris).exit_code == 3
    r = verify_paper(pts, tris, merge_duplicates=True, radius="all")
    assert r.valid and r.delaunay and "merged_duplicates" in [f.code for f in r.findings]


def test_metadata_and_errors():
    pts, tris = meshgen.random_delaunay(10, 0)
    r = verify_paper(pts, tris, file="m.obj", projection="height_field")
    assert r.file == "m.obj" and r.projection == "height_field" and r.findings[0].code == "height_field"
    assert r.seconds >= 0
    with pytest.raises(ValueError):
        verify_paper(pts, tris, radius="half")
    with pytest.raises(ValueError):
        verify_paper(np.zeros((3, 3)), tris)
    with pytest.raises(ValueError):
        paper_star(pts, 0, radius="nope")
    with pytest.raises(ValueError):
        verify_paper(pts, tris, step2="literal")
    with pytest.raises(ValueError):
        paper_star(pts, 0, hull="no")


def test_missing_edges_finding():
    # The kite's flipped diagonal (1, 3) is a Gabriel edge the mesh lacks.
    pts = np.array([[0.0, 0.0], [4.0, -1.0], [8.0, 0.0], [4.0, 1.0]])
    r = verify_paper(pts, np.array([[0, 1, 2], [0, 2, 3]]), radius="all")
    f = next(f for f in r.findings if f.code == "paper_missing_edges")
    assert f.count == 1 and f.vertices == [1, 3]


def test_library_never_prints(capsys):
    pts, tris = meshgen.random_delaunay(15, 4)
    verify_paper(pts, tris)
    out = capsys.readouterr()
    assert out.out == "" and out.err == ""


@pytest.mark.parametrize("fmt", ["obj", "ply_binary"])
def test_verify_paper_file_matches_arrays(tmp_path, fmt):
    from delcheck.paper import verify_paper_file

    pts, tris = meshgen.random_delaunay(30, 9)
    tris = meshgen.perturbed(pts, tris, 4, 9)
    path = meshgen.write(tmp_path, pts, tris, fmt)
    r = verify_paper_file(path)
    assert r.file == str(path) and r.projection in ("2d", "planar")
    assert flagged(r) == flagged(verify_paper(pts, tris))
    assert r.findings[-1].code == "method_paper"


def test_verify_paper_file_height_field(tmp_path):
    from delcheck.paper import verify_paper_file

    pts3, tris = meshgen.terrain(40, 2)
    path = meshgen.write(tmp_path, pts3, tris, "obj")
    r = verify_paper_file(path)
    assert r.projection == "height_field" and r.findings[0].code == "height_field"
    assert flagged(r) == flagged(verify_paper(pts3[:, :2], tris))
