"""``--conforming``: every interior edge locally Delaunay, every boundary edge Gabriel (issue 11, part 5).

The reference is brute force in rationals, written here: the oracle's
(tests/oracle.py) non-Delaunay edges with no edge exempt, and for each
boundary edge ``ab`` of triangle ``abc`` the exact sign of
``(a - c) . (b - c)`` in ``Fraction`` (negative: ``c`` strictly inside the
diametral circle, the edge is not Gabriel). Meshes come from Shewchuk's
Triangle: ``-pqD`` (conforming Delaunay) must pass, ``-pq`` (diametral lenses,
so boundary angles up to about 140 degrees) must fail on exactly the
reference's edges.
"""

from __future__ import annotations

import json
import math
from fractions import Fraction

import meshgen as mg
import meshio
import numpy as np
import oracle as o
import pytest
from hypothesis import given
from hypothesis import strategies as st
from test_properties import edges, meshes

from delcheck import verify, verify_file
from delcheck.cli import main
from delcheck.predicates import indiametral


def reference_non_gabriel(pts, tris) -> list[tuple[tuple[int, int], int]]:
    """Sorted ``((i, j), k)``: boundary edge (i < j) and its opposite vertex k strictly inside its diametral circle."""
    opposite = {}
    for t in np.asarray(tris).tolist():
        for u, v, w in ((t[0], t[1], t[2]), (t[1], t[2], t[0]), (t[2], t[0], t[1])):
            opposite.setdefault((min(u, v), max(u, v)), []).append(w)
    out = []
    for i, j in o.boundary_edges(tris):
        (k,) = opposite[(i, j)]
        (ax, ay), (bx, by), (cx, cy) = ((Fraction(float(x)), Fraction(float(y))) for x, y in pts[[i, j, k]])
        if (ax - cx) * (bx - cx) + (ay - cy) * (by - cy) < 0:
            out.append(((i, j), k))
    return out


def angle_at(pts, k, i, j) -> float:
    with np.errstate(over="ignore", invalid="ignore"):
        u, v = pts[i] - pts[k], pts[j] - pts[k]
    if not (np.isfinite(u).all() and np.isfinite(v).all()):
        u, v = pts[i] / 2 - pts[k] / 2, pts[j] / 2 - pts[k] / 2  # beyond half the largest float
    u, v = u / np.abs(u).max(), v / np.abs(v).max()  # scale-free: no underflow
    return math.degrees(math.atan2(abs(u[0] * v[1] - u[1] * v[0]), u[0] * v[0] + u[1] * v[1]))


def assert_conforming_agrees(pts, tris, lines=None):
    """verify(mode="conforming") against the reference; returns the report."""
    report = verify(pts, tris, lines, mode="conforming")
    assert report.valid and report.mode == "conforming"
    nd = o.non_delaunay_edges(pts, tris)  # no edge exempt: constraints included
    ng = reference_non_gabriel(pts, tris)
    assert [(tuple(d["edge"]), tuple(d["opposite"])) for d in report.non_delaunay_edges] == nd
    assert [(tuple(d["edge"]), d["opposite"]) for d in report.non_gabriel_boundary_edges] == ng
    for d in report.non_gabriel_boundary_edges:
        assert d["angle_deg"] == pytest.approx(angle_at(pts, d["opposite"], *d["edge"]), abs=1e-9)
    assert report.boundary_edges == len(o.boundary_edges(tris))
    assert report.interior_edges == len(o.interior_edges(tris))
    assert report.cocircular_edges == o.cocircular_edges(pts, tris)
    unused = o.unused_points(pts, tris)
    assert report.delaunay == (not nd and not ng and not unused and not report.missing_constraints)
    assert report.exit_code == (0 if report.delaunay else 1)
    # A conforming mesh is a constrained Delaunay one whose constraints and boundary edges pass too.
    constrained = verify(pts, tris, lines, mode="constrained")
    assert {tuple(d["edge"]) for d in constrained.non_delaunay_edges} <= {
        tuple(d["edge"]) for d in report.non_delaunay_edges
    }
    if report.delaunay:
        assert constrained.delaunay
    assert verify(pts, tris, lines, conforming=True).to_dict() | {"seconds": 0} == report.to_dict() | {"seconds": 0}
    return report


def square_with_inner_segments(opts: str):
    """[0,3]^2 with two interior constraint segments, meshed by Triangle with ``opts``."""
    verts = [(0.0, 0.0), (3.0, 0.0), (3.0, 3.0), (0.0, 3.0), (0.2, 1.0), (2.8, 1.1), (0.3, 2.0), (2.7, 1.9)]
    segs = [(0, 1), (1, 2), (2, 3), (3, 0), (4, 5), (6, 7)]
    return mg._pslg(verts, segs, None, opts)


def notched_polygon(opts: str):
    """A polygon with sharp and reflex corners, meshed by Triangle with ``opts``."""
    verts = [(0.0, 0.0), (4.0, 0.0), (4.0, 1.0), (2.2, 1.1), (4.0, 3.0), (1.0, 3.2), (0.3, 1.4), (-1.0, 2.0)]
    segs = [(i, (i + 1) % len(verts)) for i in range(len(verts))]
    return mg._pslg(verts, segs, None, opts)


DOMAINS = {
    "l_shape": mg.l_shape,
    "square_with_hole": mg.square_with_hole,
    "inner_segments": square_with_inner_segments,
    "notched": notched_polygon,
}


@pytest.mark.parametrize("area", ["a0.05", "a0.01"])
@pytest.mark.parametrize("domain", sorted(DOMAINS))
def test_triangle_pqD_output_is_conforming(domain, area):
    pts, tris, segs = DOMAINS[domain](f"pq{area}DQ")
    report = assert_conforming_agrees(pts, tris, segs)
    assert report.delaunay and report.exit_code == 0 and report.boundary_edges > 0


@pytest.mark.parametrize("area", ["a0.05", "a0.01"])
@pytest.mark.parametrize("domain", sorted(DOMAINS))
def test_triangle_pq_output_fails_on_exactly_the_obtuse_boundary_angles(domain, area):
    pts, tris, segs = DOMAINS[domain](f"pq{area}Q")
    assert reference_non_gabriel(pts, tris), "this -pq mesh has obtuse boundary angles"
    report = assert_conforming_agrees(pts, tris, segs)
    assert not report.delaunay and report.exit_code == 1
    assert all(90 < d["angle_deg"] < 180 for d in report.non_gabriel_boundary_edges)
    # the constrained check cannot see them
    assert verify(pts, tris, segs, mode="constrained").delaunay


def test_constraints_are_checked_not_fixed():
    """Triangle's -p (no Steiner points): interior segments that are not locally Delaunay fail."""
    pts, tris, segs = mg.square_with_segments(0)
    constrained = verify(pts, tris, segs, mode="constrained")
    report = assert_conforming_agrees(pts, tris, segs)
    assert constrained.delaunay and report.non_delaunay_edges
    assert report.constrained_edges == constrained.constrained_edges > 0
    assert report.interior_edges == constrained.interior_edges + constrained.constrained_edges
    # as in --constrained, a line cell must be an edge
    mesh_edges = {tuple(e) for e in o.interior_edges(tris) + o.boundary_edges(tris)}
    absent = next((i, j) for i in range(len(pts)) for j in range(i + 1, len(pts)) if (i, j) not in mesh_edges)
    missing = verify(pts, tris, np.vstack([segs, absent]), mode="conforming")
    assert missing.missing_constraints == [list(absent)] and missing.exit_code == 1


def test_right_angles_on_the_boundary_are_gabriel():
    """A grid: every boundary edge faces an exact right angle (on the diametral circle), and passes."""
    pts, tris = mg.grid(7, 5, scale=0.1)
    assert reference_non_gabriel(pts, tris) == []
    report = assert_conforming_agrees(pts, tris)
    assert report.delaunay and report.cocircular_edges > 0


def test_tolerance_accepts_non_gabriel_edges_by_angle():
    pts, tris, segs = mg.square_with_hole("pqa0.01Q")
    exact = verify(pts, tris, segs, mode="conforming")
    worst = max(d["angle_deg"] for d in exact.non_gabriel_boundary_edges)
    loose = verify(pts, tris, segs, mode="conforming", tolerance_deg=worst - 90)
    assert loose.non_gabriel_boundary_edges == [] and loose.delaunay
    assert loose.tolerated_edges == len(exact.non_gabriel_boundary_edges)
    assert [f.count for f in loose.findings if f.code == "tolerated_edges"] == [loose.tolerated_edges]
    cut = sorted(d["angle_deg"] for d in exact.non_gabriel_boundary_edges)[len(exact.non_gabriel_boundary_edges) // 2]
    half = verify(pts, tris, segs, mode="conforming", tolerance_deg=cut - 90)
    assert half.non_gabriel_boundary_edges == [d for d in exact.non_gabriel_boundary_edges if d["angle_deg"] > cut]


@given(meshes(allow_unused=False), st.data())
def test_conforming_agrees_with_the_reference(case, data):
    pts, tris, how = case
    lines = np.array(
        data.draw(st.lists(st.sampled_from(sorted(edges(tris))), max_size=6, unique=True)), dtype=np.int64
    ).reshape(-1, 2)
    assert_conforming_agrees(pts, tris, lines)


@given(
    st.lists(st.tuples(st.integers(-8, 8), st.integers(-8, 8)), min_size=3, max_size=3, unique=True),
    st.integers(-1074, 1000),
)
def test_indiametral_against_fraction(corners, exponent):
    """Integer corners times a power of two (exact, subnormals included): many exact right angles.

    The sign must be that of the integer dot product (scaling by a power of two keeps it), and
    that of the Fraction one of the floats.
    """
    scale = 2.0**exponent
    a, b, c = (np.array([x * scale, y * scale]) for x, y in corners)
    (ax, ay), (bx, by), (cx, cy) = corners
    dot = (ax - cx) * (bx - cx) + (ay - cy) * (by - cy)
    got = int(indiametral(a, b, c))
    assert got == int(indiametral(b, a, c)) == -((dot > 0) - (dot < 0))  # symmetric in a and b
    fa, fb, fc = ((Fraction(float(p[0])), Fraction(float(p[1]))) for p in (a, b, c))
    frac = (fa[0] - fc[0]) * (fb[0] - fc[0]) + (fa[1] - fc[1]) * (fb[1] - fc[1])
    assert got == -((frac > 0) - (frac < 0))


_floats = st.one_of(
    st.floats(allow_nan=False, allow_infinity=False),
    st.floats(-4, 4, allow_nan=False, width=16).map(float),
    st.sampled_from([0.0, -0.0, 5e-324, 2.0**-1022, 1.7976931348623157e308, 0.1, 0.3, 1e-300, 1e300]),
)


@given(st.lists(st.tuples(_floats, _floats), min_size=3, max_size=3))
def test_indiametral_any_finite_floats_against_fraction(corners):
    a, b, c = (np.array(p) for p in corners)
    fa, fb, fc = ((Fraction(x), Fraction(y)) for x, y in corners)
    frac = (fa[0] - fc[0]) * (fb[0] - fc[0]) + (fa[1] - fc[1]) * (fb[1] - fc[1])
    assert int(indiametral(a, b, c)) == -((frac > 0) - (frac < 0))
    rows = np.array(corners * 3)  # the same rows, vectorised and broadcast
    assert indiametral(rows[0::3], rows[1::3], rows[2]).tolist() == [int(indiametral(a, b, c))] * 3


def test_indiametral_on_and_off_thales_circles():
    """Points of the lattice circle x^2 + y^2 = 25, a few ulps in and out, far from the origin too."""
    ring = [(x, y) for x in range(-5, 6) for y in range(-5, 6) if x * x + y * y == 25 and y != 0]
    for offset in (0.0, 1e6, 2.0**40):
        for x, y in ring:
            a, b = np.array([offset - 5.0, 0.0]), np.array([offset + 5.0, 0.0])
            c = np.array([offset + x, float(y)])
            assert int(indiametral(a, b, c)) == 0
            for k in (1, 2, 5):
                inward = c.copy()
                inward[1] = np.nextafter(inward[1], 0.0)
                outward = c.copy()
                outward[1] = np.nextafter(outward[1], np.sign(y) * np.inf)
                for _ in range(k - 1):
                    inward[1] = np.nextafter(inward[1], 0.0)
                    outward[1] = np.nextafter(outward[1], np.sign(y) * np.inf)
                assert int(indiametral(a, b, inward)) == 1 and int(indiametral(b, a, outward)) == -1


def run_cli(*args):
    from click.testing import CliRunner

    result = CliRunner().invoke(main, list(map(str, args)))
    return result.exit_code, result.stdout, result.stderr


def test_cli_conforming(tmp_path):
    for opts, code in (("pqa0.02DQ", 0), ("pqa0.02Q", 1)):
        pts, tris, segs = mg.square_with_hole(opts)
        path = tmp_path / f"{opts}.vtk"
        meshio.write(
            path, meshio.Mesh(np.column_stack([pts, np.zeros(len(pts))]), [("triangle", tris), ("line", segs)])
        )
        got, out, err = run_cli("verify", "--conforming", "--format", "json", path)
        doc = json.loads(out)
        assert got == code == doc["exit_code"] and err == "" and doc["mode"] == "conforming"
        assert [(tuple(d["edge"]), d["opposite"]) for d in doc["non_gabriel_boundary_edges"]] == reference_non_gabriel(
            pts, tris
        )
        assert doc["constrained_edges"] == 0 and doc["boundary_edges"] == len(segs)
        # --constrained with --conforming is --conforming
        both = json.loads(run_cli("verify", "--conforming", "--constrained", "--format", "json", path)[1])
        assert both | {"seconds": 0} == doc | {"seconds": 0}
        got, text, _ = run_cli("verify", "--conforming", path)
        assert got == code and "conforming Delaunay check" in text
        assert ("Non-Gabriel boundary edges" in text) == (code == 1)
        assert verify_file(path, conforming=True).non_gabriel_boundary_edges == doc["non_gabriel_boundary_edges"]
    got, _, err = run_cli("verify", "--conforming", "--method", "paper", path)
    assert got == 2 and "--conforming" in err
