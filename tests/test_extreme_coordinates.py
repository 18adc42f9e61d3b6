"""Coordinates beyond half the largest float: exact verdicts, no warnings, finite report values.

A sum or a difference of two such coordinates overflows in float64. The verdicts never depend
on one (the predicates are exact), but the float parts did: the convex-hull pre-filter, the
report's edge midpoints and angles, the paper method. pytest turns delcheck's RuntimeWarnings
into errors (pyproject.toml), and the CLI turns those into exit 4, so each test below failed
before the fix (findings "overflow-warnings" and "json-infinite-location", docs/robustness.md).
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import oracle
import pytest
from click.testing import CliRunner

from delcheck import verify
from delcheck.cli import main
from delcheck.paper import verify_paper
from delcheck.report import render_json
from delcheck.validity import convex_hull

FUZZ = Path(__file__).resolve().parent / "fixtures" / "fuzz"
MAX = float(np.finfo(np.float64).max)


def run(*args):
    result = CliRunner().invoke(main, [str(a) for a in args])
    return result.exit_code, result.stdout, result.stderr


def finite_rows(doc):
    return all(
        math.isfinite(row["angle_excess_deg"]) and all(map(math.isfinite, row["location"]))
        for row in doc["non_delaunay_edges"]
    )


@pytest.mark.parametrize(
    "name, code, paper_code",
    [
        ("json_infinite_location.obj", 1, 1),  # the kite at x = 1.6e308: its diagonal is not Delaunay
        ("overflow_hull_prefilter.obj", 0, 1),  # one triangle up to 1.7e308
        ("paper_overflow.obj", 0, 1),  # the +-1.7e308 diamond (cocircular)
    ],
)
def test_reproducers_verify_without_warnings(name, code, paper_code):
    path = FUZZ / name
    for method, expected in (("exact", code), ("paper", paper_code)):
        status, out, err = run("verify", "--method", method, path)
        assert (status, err) == (expected, ""), (method, out, err)
        status, out, err = run("verify", "--method", method, "--format", "json", path)
        assert (status, err) == (expected, ""), (method, err)
        doc = json.loads(out)
        assert doc["exit_code"] == expected and finite_rows(doc)


def test_json_infinite_location_reports_the_true_midpoint():
    status, out, _ = run("verify", "--format", "json", FUZZ / "json_infinite_location.obj")
    (row,) = json.loads(out)["non_delaunay_edges"]
    assert status == 1 and row["edge"] == [0, 2] and row["opposite"] == [1, 3]
    assert row["location"] == [1.6e308, 4e306]  # the midpoint of (1.6e308, 0) and (1.6e308, 8e306)
    assert 123 < row["angle_excess_deg"] < 124  # the kite's, at any scale


def test_edge_midpoints_are_finite_and_exact_where_they_can_be():
    from delcheck.check import edge_midpoints

    pts = np.array([[MAX, -MAX], [MAX, MAX], [-MAX, 1.0], [1.0, 3.0], [0.5, 0.25]])
    mid = edge_midpoints(pts, np.array([0, 0, 3]), np.array([1, 2, 4]))
    assert mid.tolist() == [[MAX, 0.0], [0.0, -MAX / 2], [0.75, 1.625]]


def test_angle_excess_and_tolerance_beyond_the_float_range():
    # A non-Delaunay kite spanning the whole float range: its coordinate differences overflow.
    kite = np.array([[-MAX, 0.0], [0.0, -MAX / 4], [MAX, 0.0], [0.0, MAX / 4]])
    tris = np.array([[0, 1, 2], [0, 2, 3]])
    report = verify(kite, tris)
    (row,) = report.non_delaunay_edges
    assert row["edge"] == [0, 2] and row["location"] == [0.0, 0.0]
    expected = 2 * math.degrees(2 * math.atan(4)) - 180  # both opposite angles: 2 atan(4)
    assert row["angle_excess_deg"] == pytest.approx(expected)
    assert verify(kite, tris, tolerance_deg=expected - 1).non_delaunay_edges
    assert verify(kite, tris, tolerance_deg=expected + 1).delaunay
    render_json(report)  # valid JSON (allow_nan=False raises on an infinity)


def test_paper_method_beyond_the_float_range():
    kite = np.array([[-MAX, 0.0], [0.0, -MAX / 4], [MAX, 0.0], [0.0, MAX / 4]])
    tris = np.array([[0, 1, 2], [0, 2, 3]])
    small = verify_paper(kite / 2**1000, tris)
    report = verify_paper(kite, tris)
    # the same edges flagged as at a harmless scale (every decision is exact and scale-invariant)
    assert [r["edge"] for r in report.non_delaunay_edges] == [r["edge"] for r in small.non_delaunay_edges]
    for big, ref in zip(report.non_delaunay_edges, small.non_delaunay_edges):
        assert big["angle_excess_deg"] == pytest.approx(ref["angle_excess_deg"])
    json.loads(render_json(report))


def test_paper_angular_order_spanning_the_whole_float_range():
    # Found by the extreme-scale fuzz test: neighbours' coordinate differences overflow in the
    # angular sort around a vertex; the same flags as at a harmless scale, and no warning.
    import meshgen

    pts, tris = meshgen.random_delaunay(9, 98)
    huge = (pts - 0.5) * 2 * MAX
    report = verify_paper(huge, tris)
    small = verify_paper((pts - 0.5) * 2, tris)
    assert [r["edge"] for r in report.non_delaunay_edges] == [r["edge"] for r in small.non_delaunay_edges]
    json.loads(render_json(report))


@pytest.mark.parametrize("seed", range(20))
def test_convex_hull_of_huge_points_is_exact(seed):
    rng = np.random.default_rng(seed)
    pts = rng.uniform(-1, 1, size=(40, 2)) * MAX
    hull = convex_hull(pts)
    assert sorted(hull.tolist()) == sorted(convex_hull(pts / 2**1000).tolist())  # exact scaling
    turns = zip(hull, np.roll(hull, -1), np.roll(hull, -2))
    assert all(oracle.orient(pts[a], pts[b], pts[c]) > 0 for a, b, c in turns)


# ---------------------------------------------------------------------------
# delcheck star and delcheck plot (open finding 1 of docs/robustness.md until they were fixed: the
# star's angles and the plot's extent differenced coordinates, RuntimeWarning, exit 4 or NaN in JSON)

#: A square spanning the whole float range (cocircular: its diagonal is Delaunay, excess 0), and a
#: quadrilateral whose diagonal 0-2 is not Delaunay; every angle opposite a diagonal is measured
#: between coordinate differences beyond the largest float.
SQUARE = np.array([[-MAX, -MAX], [MAX, -MAX], [MAX, MAX], [-MAX, MAX]]), np.array([[0, 1, 2], [0, 2, 3]])
SPINDLE = (
    np.array([[-MAX, -MAX], [0.9 * MAX, -0.9 * MAX], [MAX, MAX], [-0.9 * MAX, 0.9 * MAX]]),
    np.array([[0, 1, 2], [0, 2, 3]]),
)


def write_obj(path, points, triangles):
    lines = [f"v {float(x)!r} {float(y)!r} 0" for x, y in points]
    lines += ["f " + " ".join(str(int(i) + 1) for i in t) for t in triangles]
    path.write_text("\n".join(lines) + "\n")
    return path


def strict_json(text):
    """json.loads that refuses NaN and Infinity (Python's json.dumps writes them by default)."""

    def refuse(constant):
        raise ValueError(f"not JSON: {constant}")

    return json.loads(text, parse_constant=refuse)


@pytest.mark.parametrize("name, mesh, code", [("square", SQUARE, 0), ("spindle", SPINDLE, 1)])
@pytest.mark.parametrize("vertex", range(4))
def test_star_beyond_the_float_range(tmp_path, name, mesh, code, vertex):
    import delcheck

    points, tris = mesh
    path = write_obj(tmp_path / f"{name}.obj", points, tris)
    status, out, err = run("star", "--format", "json", path, vertex)
    doc = strict_json(out)
    # The verdicts of the same mesh at a harmless scale (the exact predicates are scale-invariant).
    small = delcheck.star(points / 2**1000, tris, vertex=vertex).to_dict()
    interior = vertex in (0, 2)  # the diagonal 0-2 is in the stars of 0 and 2 only
    assert (status, err) == ((code if interior else 0), ""), out
    assert doc["exit_code"] == status and doc["link"] == small["link"]
    for big, ref in zip(doc["edges"], small["edges"], strict=True):
        assert {k: v for k, v in big.items() if k != "angle_excess_deg"} == {
            k: v for k, v in ref.items() if k != "angle_excess_deg"
        }
        if ref["angle_excess_deg"] is None:
            assert big["angle_excess_deg"] is None
        else:
            assert math.isfinite(big["angle_excess_deg"])
            assert big["angle_excess_deg"] == pytest.approx(ref["angle_excess_deg"], abs=1e-9)
    if interior:
        (diagonal,) = [e for e in doc["edges"] if not e["boundary"]]
        assert diagonal["cocircular"] == (name == "square") and diagonal["delaunay"] == (name == "square")
    status, out, err = run("star", path, vertex)  # the text table too
    assert (status, err) == ((code if interior else 0), "") and "nan" not in out.lower()


def test_star_angle_excess_at_the_largest_float():
    import delcheck

    (row,) = [e for e in delcheck.star(*SPINDLE, vertex=0).edges if not e.boundary]
    # both angles opposite the diagonal are those between (-1.9, -0.1) and (0.1, 1.9)
    angle = math.degrees(math.atan2(1.9 * 1.9 - 0.1 * 0.1, -0.19 - 0.19))
    assert row.edge == [0, 2] and not row.delaunay
    assert row.angle_excess_deg == pytest.approx(2 * angle - 180)


@pytest.mark.parametrize(
    "options", [(), ("--zoom",), ("--star", "0", "--zoom"), ("--repaired",), ("--method", "paper", "--zoom")]
)
@pytest.mark.parametrize(
    "name, mesh", [("square", SQUARE), ("spindle", SPINDLE), ("diamond", None)]
)  # the reproducer paper_overflow.obj
def test_plot_beyond_the_float_range(tmp_path, options, name, mesh):
    pytest.importorskip("matplotlib")
    import warnings

    path = FUZZ / "paper_overflow.obj" if mesh is None else write_obj(tmp_path / f"{name}.obj", *mesh)
    out = tmp_path / "picture.png"
    with warnings.catch_warnings():
        warnings.simplefilter("error", RuntimeWarning)  # matplotlib's own overflow warnings too
        status, _, err = run("plot", *options, path, out)
    assert status == 0 and err.startswith("wrote "), err
    assert out.read_bytes().startswith(b"\x89PNG\r\n\x1a\n")


def test_plot_figure_limits_are_finite_at_every_scale():
    pytest.importorskip("matplotlib")
    from delcheck.plot import figure

    points, tris = SPINDLE
    for exponent in (0, -1000, -2050, -2090):  # the largest float down to subnormals (2**-1066)
        fig = figure(np.ldexp(points, exponent), tris, bad_edges=[[0, 2]], star_vertex=0, zoom=True)
        x0, x1 = fig.axes[0].get_xlim()
        y0, y1 = fig.axes[0].get_ylim()
        assert all(map(math.isfinite, (x0, x1, y0, y1))) and x1 - x0 > 0 and y1 - y0 > 0
        # the same picture at every scale: the limits are those of the points scaled by a power of two
        assert (x1 - x0) / (y1 - y0) == pytest.approx(1.0)
