"""Quality gates: exact against a brute-force Fraction reference, on Triangle's and scipy's meshes."""

import json
import math
from fractions import Fraction

import meshgen
import numpy as np
import oracle
import pytest
from click.testing import CliRunner
from hypothesis import given
from hypothesis import strategies as st

from delcheck.cli import main
from delcheck.predicates import angle_below
from delcheck.quality import WORST_NAMED, assess, min_angle_threshold, radius_edge_threshold


def run(*args):
    result = CliRunner().invoke(main, list(map(str, args)), catch_exceptions=False)
    return result.exit_code, result.stdout, result.stderr


def reference_below(points, triangles, cos2: Fraction) -> list[int]:
    """Triangles with an acute angle whose squared cosine exceeds ``cos2``, by brute force."""
    P = oracle.exact_points(points)
    below = []
    for t, (i, j, k) in enumerate(np.asarray(triangles).tolist()):
        for apex, b, c in ((i, j, k), (j, k, i), (k, i, j)):
            s, c2 = oracle.angle_cos2(P, apex, b, c)
            if s > 0 and c2 > cos2:
                below.append(t)
                break
    return below


def float_min_angles(points, triangles) -> list[float]:
    """Minimum angles in degrees, with acos of the exact squared cosine (an independent float measure)."""
    P = oracle.exact_points(points)
    out = []
    for i, j, k in np.asarray(triangles).tolist():
        angles = []
        for apex, b, c in ((i, j, k), (j, k, i), (k, i, j)):
            s, c2 = oracle.angle_cos2(P, apex, b, c)
            angles.append(math.degrees(math.acos(s * math.sqrt(c2))))
        out.append(min(angles))
    return out


coordinate = st.floats(-1e3, 1e3, allow_nan=False, allow_infinity=False, width=64)
point = st.tuples(coordinate, coordinate)


@given(
    st.lists(st.tuples(point, point, point), min_size=1, max_size=20),
    st.sampled_from(
        [
            Fraction(1, 4),
            Fraction(1, 2),
            Fraction(3, 4),
            Fraction(0),
            Fraction(1),
            Fraction(math.cos(math.radians(20)) ** 2),
        ]
    ),
)
def test_angle_below_matches_the_fraction_reference(rows, cos2):
    apex, b, c = (np.array([r[k] for r in rows]) for k in range(3))
    got = angle_below(apex, b, c, cos2)
    P = [tuple(map(Fraction, p)) for r in rows for p in r]
    expected = []
    for n in range(len(rows)):
        (ax, ay), (bx, by), (cx, cy) = P[3 * n : 3 * n + 3]
        dot = (bx - ax) * (cx - ax) + (by - ay) * (cy - ay)
        lengths = ((bx - ax) ** 2 + (by - ay) ** 2) * ((cx - ax) ** 2 + (cy - ay) ** 2)
        expected.append(dot > 0 and dot * dot > cos2 * lengths)
    assert got.tolist() == expected


@pytest.mark.parametrize("scale", [1.0, 1e-200, 1e200, 3.0**-40])
def test_angle_below_is_exact_at_the_threshold(scale):
    # 45 degrees exactly, and the two neighbouring floats of the far corner's y.
    ys = np.array([np.nextafter(1.0, 0.0), 1.0, np.nextafter(1.0, 2.0)]) * scale
    apex = np.zeros((3, 2))
    b = np.tile([scale, 0.0], (3, 1))
    c = np.column_stack([np.full(3, scale), ys])
    assert angle_below(apex, b, c, Fraction(1, 2)).tolist() == [True, False, False]


def test_right_isosceles_triangles_pass_45_exactly_and_fail_just_above(tmp_path):
    pts, tris = meshgen.grid(6, 6)  # unit squares split by a diagonal: every angle 45 or 90 degrees
    path = meshgen.write(tmp_path / "grid.obj", pts, tris, "obj")
    assert run("verify", "--min-angle", 45, path)[0] == 0
    code, out, _ = run("verify", "--format", "json", "--min-angle", 45.000001, path)
    assert code == 1
    assert json.loads(out)["quality"]["gates"]["failing_triangles"] == len(tris)


def test_triangle_q20_passes_min_angle_20(tmp_path):
    points = meshgen.random_points(60, seed=3)
    verts, tris = meshgen.triangle_delaunay(points, "q20Q")
    assert len(verts) > len(points)  # Triangle added Steiner points to meet the bound
    cos2, _ = min_angle_threshold(20)
    assert reference_below(verts, tris, cos2) == []
    path = meshgen.write(tmp_path / "q20.ply", verts, tris, "ply_binary")
    # Steiner points on hull edges are rounded off the hull: check the mesh's own domain.
    code, out, err = run("verify", "--constrained", "--format", "json", "--min-angle", 20, path)
    assert code == 0 and err == ""
    quality = json.loads(out)["quality"]
    assert quality["gates"]["passed"] is True and quality["gates"]["failing_triangles"] == 0
    assert quality["min_angle_deg"] == pytest.approx(min(float_min_angles(verts, tris)), abs=1e-9)
    assert quality["min_angle_deg"] >= 20


def test_random_delaunay_fails_min_angle_20_naming_its_worst_triangles(tmp_path):
    points, tris = meshgen.random_delaunay(80, seed=4)
    cos2, _ = min_angle_threshold(20)
    expected = reference_below(points, tris, cos2)
    assert len(expected) > WORST_NAMED
    angles = float_min_angles(points, tris)
    worst = sorted(expected, key=lambda t: (angles[t], t))[:WORST_NAMED]
    path = meshgen.write(tmp_path / "random.obj", points, tris, "obj")
    code, out, _ = run("verify", "--format", "json", "--min-angle", 20, path)
    assert code == 1
    doc = json.loads(out)
    assert doc["delaunay"] is True and doc["exit_code"] == 1
    gates = doc["quality"]["gates"]
    assert gates["failing_triangles"] == len(expected)
    assert [row["triangle"] for row in gates["worst_failing"]] == worst
    for row in gates["worst_failing"]:
        assert row["vertices"] == tris[row["triangle"]].tolist()
        assert row["min_angle_deg"] == pytest.approx(angles[row["triangle"]], abs=1e-9)
    histogram = doc["quality"]["min_angle_histogram"]["counts"]
    assert histogram == np.histogram(angles, bins=[0, 10, 20, 30, 40, 50, 60])[0].tolist()
    code, text, _ = run("verify", "--min-angle", 20, path)
    assert code == 1 and "QUALITY GATE FAILED" in text and f"failed by {len(expected)} triangles" in text
    assert str(worst[0]) in text


@pytest.mark.parametrize("ratio", [1.0, 1.4619022, 2.0, 5.0])
def test_radius_edge_gate_matches_the_exact_circumradius(ratio):
    points, tris = meshgen.random_delaunay(60, seed=5)
    P = oracle.exact_points(points)
    limit = Fraction(ratio) ** 2
    expected = [t for t, tri in enumerate(tris.tolist()) if oracle.radius_edge_ratio_sq(P, tri) > limit]
    assert expected  # random points have worse triangles than any of these ratios
    quality = assess(points, tris, max_radius_edge_ratio=ratio)
    assert quality.failing_count == len(expected)
    assert {row["triangle"] for row in quality.failing} <= set(expected)
    assert quality.max_radius_edge_ratio == pytest.approx(
        max(math.sqrt(oracle.radius_edge_ratio_sq(P, t)) for t in tris.tolist()), rel=1e-9
    )


def test_equilateral_bound_and_thresholds():
    assert radius_edge_threshold(2.0) == Fraction(15, 16)
    assert min_angle_threshold(30) == (Fraction(3, 4), 0.0)
    for t in np.linspace(1e-6, 60, 2001)[:-1]:
        cos2, err = min_angle_threshold(t)
        assert 0 < err < 5e-14
        # The threshold's angle, from the rational, within the bound (up to acos's own rounding).
        assert abs(math.degrees(math.asin(math.sqrt(1 - cos2))) - t) <= err + 4e-15 * t
    with pytest.raises(ValueError):
        min_angle_threshold(61)
    with pytest.raises(ValueError):
        radius_edge_threshold(0.5)


def test_gate_usage_errors(tmp_path):
    points, tris = meshgen.random_delaunay(10, seed=6)
    path = meshgen.write(tmp_path / "m.obj", points, tris, "obj")
    for args in (("--min-angle", 0), ("--min-angle", 61), ("--max-radius-edge-ratio", 0.5)):
        code, out, err = run("verify", *args, path)
        assert code == 2 and out == ""


def test_plot_fills_the_triangles_below_the_gate(tmp_path):
    pytest.importorskip("matplotlib")
    from delcheck.plot import plot_file

    points, tris = meshgen.random_delaunay(40, seed=8)
    path = meshgen.write(tmp_path / "m.obj", points, tris, "obj")
    out, report = plot_file(path, tmp_path / "m.svg", min_angle_deg=20)
    expected = reference_below(points, tris, min_angle_threshold(20)[0])
    assert report.quality.failing_ids.tolist() == expected and expected
    svg = out.read_text()
    assert svg.count("fill: #ffb347") == len(expected) + 1  # one orange polygon per failing triangle, and the legend
    code, _, err = run("plot", path, tmp_path / "n.png", "--min-angle", 20)
    assert code == 0 and f"{len(expected)} triangles below the gate in orange" in err


@pytest.mark.parametrize("divisor, rotation", [(10, None), (3, None), (10, 0.3)])
def test_gate_at_45_degrees_on_near_square_grids(divisor, rotation):
    # Coordinates i/10 or i/3 are not exact: cells are squares only to within an ulp, so many
    # 45-degree angles are a hair below or above it, within the float filter's error bound.
    points, tris = meshgen.grid(9, 9, divisor=divisor, rotation=rotation)
    expected = reference_below(points, tris, Fraction(1, 2))
    quality = assess(points, tris, min_angle_deg=45)
    assert quality.failing_ids.tolist() == expected
    assert 0 < len(expected) < len(tris)
