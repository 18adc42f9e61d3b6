"""Triangle's own files (.node, .ele, .poly): read, judged exactly, written, refused.

The meshes are the real Triangle output the ``triangle`` package ships in its
``data/`` folder. Each reference is built here from ``triangle.load`` (the
package's own reader, which shares nothing with delcheck's) and the exact
Fraction oracle; nothing expected is written down by hand.
"""

from __future__ import annotations

import json
import os
import shutil
from pathlib import Path

import meshgen
import numpy as np
import oracle
import pytest
import triangle
from click.testing import CliRunner

from delcheck import verify_file
from delcheck.cli import main
from delcheck.errors import ReadError, WriteError
from delcheck.formats import triangle as triangle_format
from delcheck.io import read_mesh, write_mesh

DATA = Path(triangle.__file__).resolve().parent / "data"
MESHES = sorted(p.name[:-4] for p in DATA.glob("*.ele"))


def run(*args):
    result = CliRunner().invoke(main, list(map(str, args)))
    assert result.exception is None or isinstance(result.exception, SystemExit), repr(result.exception)
    return result.exit_code, result.stdout, result.stderr


# ---------------------------------------------------------------------------
# The reference: triangle.load and the exact oracle


def _cross(o, a, b) -> int:
    return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])


def hull_edges(points) -> set[frozenset]:
    """Exact convex hull edges (collinear hull points kept as vertices), by coordinates:
    Andrew's monotone chain on the oracle's exact integer points (gift wrapping, the oracle's
    own, is too slow for greenland's 33,343 points; the two are compared on the small meshes)."""
    exact = oracle.exact_points(points)
    integer = oracle._integer_points(points)
    by_integer = dict(zip(integer, exact))
    pts = sorted(set(integer))
    chains = []
    for sequence in (pts, pts[::-1]):
        chain: list = []
        for p in sequence:
            while len(chain) >= 2 and _cross(chain[-2], chain[-1], p) < 0:
                chain.pop()
            chain.append(p)
        chains.append(chain[:-1])
    cycle = chains[0] + chains[1]
    return {frozenset((by_integer[cycle[i]], by_integer[cycle[(i + 1) % len(cycle)]])) for i in range(len(cycle))}


_REFERENCES: dict[str, dict] = {}


def reference(name: str) -> dict:
    """Everything the verdicts of both modes need, from triangle.load and the oracle (cached)."""
    if name in _REFERENCES:
        return _REFERENCES[name]
    d = triangle.load(str(DATA), name)
    pts, tris = d["vertices"], d["triangles"].astype(np.int64)
    segments = d.get("segments", np.zeros((0, 2), dtype=np.int64)).astype(np.int64)
    problems = oracle.mesh_problems(pts, tris)
    assert not problems, (name, problems[:3])  # Triangle's output is a valid CCW triangulation
    exact = oracle.exact_points(pts)
    assert len(set(exact)) == len(pts), name  # no repeated points
    tests = list(oracle._local_tests(pts, tris, None))  # (edge, opposite pair, incircle sign) per interior edge
    incidence = oracle._edge_map(oracle._triangles(tris))
    boundary = {frozenset((exact[i], exact[j])) for (i, j), inc in incidence.items() if len(inc) == 1}
    edges = set(incidence)
    fixed = {(int(min(a, b)), int(max(a, b))) for a, b in segments.tolist()}
    ref = {
        "data": d,
        "points": pts,
        "triangles": tris,
        "segments": segments,
        "tests": tests,
        "unused": oracle.unused_points(pts, tris),
        "hull": boundary == hull_edges(pts),
        "fixed": fixed,
        "missing": sorted(e for e in fixed if e not in edges),
    }
    _REFERENCES[name] = ref
    return ref


def expected_report(name: str, mode: str) -> dict:
    ref = reference(name)
    fixed = ref["fixed"] if mode == "constrained" else set()
    checked = [(e, kl, s) for e, kl, s in ref["tests"] if e not in fixed]
    failing = [[list(e), list(kl)] for e, kl, s in checked if s > 0]
    delaunay = (
        not failing
        and not ref["unused"]
        and (mode == "constrained" or ref["hull"])
        and not (mode == "constrained" and ref["missing"])
    )
    return {
        "valid": True,
        "delaunay": delaunay,
        "non_delaunay_edges": failing,
        "unused_points": ref["unused"],
        "boundary_is_convex_hull": ref["hull"],
        "cocircular_edges": sum(1 for *_, s in checked if s == 0),
        "interior_edges": len(checked),
        "missing_constraints": [list(e) for e in ref["missing"]] if mode == "constrained" else [],
        "exit_code": 0 if delaunay else 1,
    }


def test_the_data_folder_has_triangle_output():
    assert len(MESHES) >= 15 and "A.1" in MESHES and "greenland" in MESHES


def test_monotone_chain_hull_is_the_oracles_gift_wrapping():
    for name in MESHES:
        pts = reference(name)["points"]
        if len(pts) <= 200:
            assert hull_edges(pts) == oracle.convex_hull_edges(pts), name


@pytest.mark.parametrize("name", MESHES)
def test_read_equals_triangle_load(name):
    ref = reference(name)
    d = ref["data"]
    mesh = read_mesh(DATA / f"{name}.ele")
    assert mesh.file_format == "triangle"
    assert mesh.points.dtype == np.float64 and mesh.points.tobytes() == np.asarray(d["vertices"], np.float64).tobytes()
    assert np.array_equal(mesh.triangles, ref["triangles"]) and mesh.triangles.dtype == np.int64
    assert np.array_equal(mesh.lines, ref["segments"]) and mesh.lines.shape[1:] == (2,)
    if "vertex_markers" in d:
        assert np.array_equal(mesh.point_data["triangle:marker"], d["vertex_markers"][:, 0])
    for i in range(d["vertex_attributes"].shape[1] if "vertex_attributes" in d else 0):
        assert np.array_equal(mesh.point_data[f"triangle:attribute_{i}"], d["vertex_attributes"][:, i])
    for i in range(d["triangle_attributes"].shape[1] if "triangle_attributes" in d else 0):
        assert np.array_equal(mesh.triangle_data[f"triangle:attribute_{i}"], d["triangle_attributes"][:, i])
    if "segment_markers" in d:
        assert np.array_equal(mesh.line_data["triangle:marker"], d["segment_markers"][:, 0])


@pytest.mark.parametrize("mode", ["delaunay", "constrained"])
@pytest.mark.parametrize("name", MESHES)
def test_every_data_mesh_is_judged_exactly(name, mode):
    report = verify_file(DATA / f"{name}.ele", mode=mode)
    expected = expected_report(name, mode)
    got = {key: getattr(report, key) for key in expected if key != "non_delaunay_edges"}
    got["non_delaunay_edges"] = [[e["edge"], e["opposite"]] for e in report.non_delaunay_edges]
    assert got == expected


def test_the_data_has_both_verdicts():
    """The comparison above is not vacuous: the default mode passes some meshes and fails
    others, some on non-Delaunay edges, and some meshes have segments."""
    assert {expected_report(n, "delaunay")["delaunay"] for n in MESHES} == {True, False}
    assert any(expected_report(n, "delaunay")["non_delaunay_edges"] for n in MESHES)
    assert any(expected_report(n, "constrained")["delaunay"] for n in MESHES)
    assert any(reference(n)["fixed"] for n in MESHES)


def test_cli_verify_constrained_uses_the_poly_segments(tmp_path):
    """la.1 (triangle -p): not Delaunay, but constrained Delaunay with its .poly's 499 segments;
    without the .poly beside it, the constrained check has no segments and fails."""
    code, out, err = run("verify", "--format", "json", DATA / "la.1.ele")
    assert code == expected_report("la.1", "delaunay")["exit_code"] == 1 and err == ""
    code, out, err = run("verify", "--constrained", "--format", "json", DATA / "la.1.ele")
    doc = json.loads(out)
    assert code == 0 and err == "" and doc["delaunay"] is True
    assert doc["constrained_edges"] == sum(1 for e, *_ in reference("la.1")["tests"] if e in reference("la.1")["fixed"])
    for ext in ("node", "ele"):
        shutil.copy(DATA / f"la.1.{ext}", tmp_path / f"la.1.{ext}")
    code, out, err = run("verify", "--constrained", "--format", "json", tmp_path / "la.1.ele")
    assert code == 1 and json.loads(out)["non_delaunay_edges"]


# ---------------------------------------------------------------------------
# The format's rules, on small hand-made files


SQUARE_NODE = "4 2 0 1\n1 0 0 1\n2 1 0 1\n3 1 1 1\n4 0 1 1\n"
SQUARE_ELE = "2 3 0\n1 1 2 3\n2 1 3 4\n"


def write_set(
    directory: Path, name: str = "m", node: str = SQUARE_NODE, ele: str = SQUARE_ELE, poly: str | None = None
) -> Path:
    (directory / f"{name}.node").write_text(node)
    (directory / f"{name}.ele").write_text(ele)
    if poly is not None:
        (directory / f"{name}.poly").write_text(poly)
    return directory / f"{name}.ele"


def as_triangle_load(path: Path):
    return triangle.load(str(path.parent), path.name[:-4])


def test_zero_based_numbering_comments_blank_lines_and_short_headers(tmp_path):
    node = (
        "# vertices, numbered from 0\n\n4 2  # no attributes, markers not given\n"
        "0 0 0\n1 1 0 # a comment after a vertex\n\n2 1 1\n3 0 1\n# the end"
    )
    ele = "2\n0 0 1 2\n1 0 2 3\n"
    poly = "0 2 0 0\n1 0\n0 0 2\n0\n"
    mesh = read_mesh(write_set(tmp_path, node=node, ele=ele, poly=poly))
    assert mesh.points.tolist() == [[0, 0], [1, 0], [1, 1], [0, 1]]
    assert mesh.triangles.tolist() == [[0, 1, 2], [0, 2, 3]] and mesh.lines.tolist() == [[0, 2]]
    assert mesh.point_data == {} and mesh.triangle_data == {} and mesh.line_data == {}
    one_based = read_mesh(write_set(tmp_path, "one"))
    assert one_based.triangles.tolist() == mesh.triangles.tolist()


def test_a_poly_with_its_own_vertices_must_list_the_nodes(tmp_path):
    poly = "4 2 0 0\n1 0 0\n2 1 0\n3 1 1\n4 0 1\n2 1\n1 1 3 7\n2 2 3 8\n1\n1 5 5\n1\n1 0.5 0.5 1 0.1\n"
    mesh = read_mesh(write_set(tmp_path, poly=poly))
    assert mesh.lines.tolist() == [[0, 2], [1, 2]] and mesh.line_data["triangle:marker"].tolist() == [7, 8]
    assert np.array_equal(mesh.lines, as_triangle_load(tmp_path / "m.ele")["segments"])
    other = poly.replace("4 0 1\n", "4 0 2\n", 1)
    with pytest.raises(ReadError, match=r"m\.poly: lists 4 vertices that are not the \.node's"):
        read_mesh(write_set(tmp_path, poly=other))


BAD_FILES = [
    # (which file, its text, the message)
    (
        "node",
        "4 2 0 1\n1 0 0 1\n2 1 0\n3 1 1 1\n4 0 1 1\n",
        r"^m\.node line 3: 3 fields, expected 4 \(vertex number, x, y, marker\)$",
    ),
    ("node", "4 3 0 0\n1 0 0 0\n", r"^m\.node line 1: dimension 3"),
    ("node", "4 2 0 2\n", r"^m\.node line 1: 2 boundary markers per vertex, expected 0 or 1$"),
    (
        "node",
        "4 2 0 1\n2 0 0 1\n3 1 0 1\n4 1 1 1\n5 0 1 1\n",
        r"^m\.node line 2: vertex numbers must start at 0 or 1, not at 2$",
    ),
    ("node", "4 2 0 1\n1 0 0 1\n2 1 0 1\n4 1 1 1\n5 0 1 1\n", r"^m\.node line 4: vertex number 4 where 3 was expected"),
    ("node", "4 2 0 1\n1 0 0 1\n2 1 0 1\n3 1 x 1\n4 0 1 1\n", r"^m\.node line 4: 'x' is not a number$"),
    (
        "node",
        "4 2 0 1\n1 0 0 1\n2 1 0 1\n3 1 1 1.5\n4 0 1 1\n",
        r"^m\.node line 4: boundary marker 1\.5 is not an integer$",
    ),
    (
        "node",
        "5 2 0 1\n1 0 0 1\n2 1 0 1\n3 1 1 1\n4 0 1 1\n",
        r"^m\.node: 5 vertices declared, 4 found \(truncated file\?\)$",
    ),
    ("node", "# only a comment\n", r"^m\.node: no vertex count line"),
    ("node", "0 2 0 0\n", r"^m\.node: no vertices$"),
    ("node", "4 2 0 1 7\n", r"^m\.node line 1: 5 numbers where the vertex count line has at most 4"),
    ("node", "-4 2 0 1\n", r"^m\.node line 1: vertices must not be negative"),
    ("node", "4 2 0 1\n1 0 0 1\n2 1\x000 1\n", r"^m\.node line 3: not a text file"),
    ("ele", "2 6 0\n1 1 2 3 5 6 7\n", r"^line 1: 6 nodes per triangle \(quadratic elements, triangle -o2\)"),
    ("ele", "2 4 0\n", r"^line 1: 4 nodes per triangle, expected 3$"),
    ("ele", "2 3 0\n1 1 2 3\n2 1 3\n", r"^line 3: 3 fields, expected 4 \(triangle number, 3 corners\)$"),
    ("ele", "2 3 1\n1 1 2 3 0.5\n3 1 3 4 0.5\n", r"^line 3: triangle number 3 where 2 was expected"),
    ("ele", "2 3 0\n1 1 2 3\n2 1 3 4.5\n", r"^line 3: vertex number 4\.5 is not an integer$"),
    ("ele", "2 x 0\n", r"^line 1: 'x' in the triangle count line is not an integer$"),
    (
        "poly",
        "0 2 0 0\n1 1\n1 1 3\n0\n",
        r"^m\.poly line 3: 3 fields, expected 4 \(segment number, endpoint, endpoint, marker\)$",
    ),
    ("poly", "0 2 0 0\n1 0\n1 1 3\n", r"^m\.poly: no hole count line"),
    ("poly", "0 2 0 0\n1 0\n1 1 3\n1\n2 0.5 0.5\n", r"^m\.poly line 5: hole numbers must start at 0 or 1, not at 2$"),
]


@pytest.mark.parametrize("which, text, message", BAD_FILES, ids=[f"{w}-{i}" for i, (w, _, _) in enumerate(BAD_FILES)])
def test_bad_files_are_one_line_naming_file_and_line(tmp_path, which, text, message):
    files = {"node": SQUARE_NODE, "ele": SQUARE_ELE, "poly": None, which: text}
    path = write_set(tmp_path, **files)
    with pytest.raises(ReadError, match=message):
        read_mesh(path)
    before = {p.name: p.read_bytes() for p in tmp_path.iterdir()}
    code, out, err = run("verify", path)
    assert code == 2 and out == "" and err.count("\n") == 1 and err.startswith(f"delcheck: {path}: ")
    assert "Traceback" not in err
    assert {p.name: p.read_bytes() for p in tmp_path.iterdir()} == before


def test_missing_node_and_tetgen_not_tried(tmp_path):
    (tmp_path / "m.ele").write_text(SQUARE_ELE)
    code, out, err = run("verify", tmp_path / "m.ele")
    assert (
        code == 2
        and err == f"delcheck: {tmp_path / 'm.ele'}: no m.node beside it (Triangle's vertices are in the .node)\n"
    )
    code, out, err = run("verify", "--input-format", "triangle", write_set(tmp_path, "t").with_suffix(".ele"))
    assert code == 0


def test_nan_coordinates_read_and_reported_invalid(tmp_path):
    path = write_set(tmp_path, node=SQUARE_NODE.replace("3 1 1 1", "3 nan 1 1"))
    assert np.isnan(read_mesh(path).points[2, 0])
    assert run("verify", path)[0] == 3


def test_index_out_of_range_is_a_validity_finding(tmp_path):
    path = write_set(tmp_path, ele="2 3 0\n1 1 2 3\n2 1 3 5\n")
    assert read_mesh(path).triangles.tolist() == [[0, 1, 2], [0, 2, 4]]
    code, out, err = run("verify", "--format", "json", path)
    assert code == 3 and "index_out_of_range" in [f["code"] for f in json.loads(out)["findings"]]


# ---------------------------------------------------------------------------
# Writing, read back by triangle.load


def test_write_round_trips_through_triangle_load(tmp_path):
    rng = np.random.default_rng(3)
    pts, tris = meshgen.random_delaunay(30, seed=3)
    pts = pts * np.array([1e-7, 3e5]) + np.array([-0.0, 1 / 3])  # odd values: repr must read back exactly
    segments = np.array([[0, 1], [4, 7]])
    point_data = {
        "triangle:marker": rng.integers(-5, 9, len(pts)),
        "triangle:attribute_0": rng.normal(size=len(pts)),
        "triangle:attribute_1": rng.normal(size=len(pts)),
        "quality": np.ones(len(pts)),
    }
    triangle_data = {"triangle:attribute_0": rng.normal(size=len(tris))}
    write_mesh(
        tmp_path / "w.1.ele",
        pts,
        tris,
        point_data=point_data,
        triangle_data=triangle_data,
        lines=segments,
        line_data={"triangle:marker": np.array([3, 4])},
    )
    assert sorted(p.name for p in tmp_path.iterdir()) == ["w.1.ele", "w.1.node", "w.1.poly"]
    back = triangle.load(str(tmp_path), "w.1")
    assert back["vertices"].tobytes() == pts.tobytes()
    assert np.array_equal(back["triangles"], tris)
    assert np.array_equal(back["vertex_markers"][:, 0], point_data["triangle:marker"])
    assert (
        back["vertex_attributes"].tobytes()
        == np.column_stack([point_data["triangle:attribute_0"], point_data["triangle:attribute_1"]]).tobytes()
    )
    assert back["triangle_attributes"][:, 0].tobytes() == triangle_data["triangle:attribute_0"].tobytes()
    assert np.array_equal(back["segments"], segments) and back["segment_markers"][:, 0].tolist() == [3, 4]
    mine = read_mesh(tmp_path / "w.1.ele")
    assert mine.points.tobytes() == pts.tobytes() and np.array_equal(mine.triangles, tris)
    assert set(mine.point_data) == {"triangle:marker", "triangle:attribute_0", "triangle:attribute_1"}


def test_write_without_segments_writes_no_poly_but_replaces_a_stale_one(tmp_path):
    pts, tris = meshgen.random_delaunay(12, seed=4)
    write_mesh(tmp_path / "a.ele", pts, tris)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.ele", "a.node"]
    (tmp_path / "a.poly").write_text("0 2 0 0\n1 0\n1 1 2\n0\n")
    write_mesh(tmp_path / "a.ele", pts, tris)
    assert read_mesh(tmp_path / "a.ele").lines.shape == (0, 2)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.ele", "a.node", "a.poly"]


def test_write_refuses_z_and_leaves_nothing(tmp_path):
    pts, tris = meshgen.random_delaunay(8, seed=5)
    with pytest.raises(WriteError, match="non-zero z"):
        write_mesh(tmp_path / "z.ele", np.column_stack([pts, pts[:, 0]]), tris)
    assert list(tmp_path.iterdir()) == []
    write_mesh(tmp_path / "z.ele", np.column_stack([pts, np.zeros(len(pts))]), tris)
    assert read_mesh(tmp_path / "z.ele").points.tobytes() == pts.tobytes()


def test_repair_writes_triangle_files_keeping_markers(tmp_path):
    """box.4 with flipped edges, repaired in constrained mode into .node/.ele/.poly: triangle.load
    reads the vertices and markers unchanged, the segments with their markers, and the oracle
    finds every non-segment interior edge locally Delaunay."""
    ref = reference("box.4")
    tris = meshgen.perturbed(ref["points"], ref["triangles"], 25, seed=6, fixed=ref["segments"].tolist())
    assert oracle.non_delaunay_edges(ref["points"], tris, fixed=ref["segments"].tolist())
    write_mesh(
        tmp_path / "in.ele",
        ref["points"],
        tris,
        point_data=read_mesh(DATA / "box.4.ele").point_data,
        lines=ref["segments"],
        line_data=read_mesh(DATA / "box.4.ele").line_data,
    )
    code, out, err = run("repair", "--constrained", "--format", "json", tmp_path / "in.ele", tmp_path / "out.ele")
    assert code == 0 and err == "" and json.loads(out)["flips"] > 0
    back = triangle.load(str(tmp_path), "out")
    d = ref["data"]
    assert back["vertices"].tobytes() == d["vertices"].tobytes()
    assert np.array_equal(back["vertex_markers"], d["vertex_markers"])
    assert oracle.mesh_problems(back["vertices"], back["triangles"]) == []
    assert oracle.non_delaunay_edges(back["vertices"], back["triangles"], fixed=back["segments"].tolist()) == []

    def seg(s, m):
        return sorted((min(a, b), max(a, b), int(k)) for (a, b), k in zip(s.tolist(), m[:, 0]))

    assert seg(back["segments"], back["segment_markers"]) == seg(d["segments"], d["segment_markers"])


def test_line_sources_follow_split_segments():
    from delcheck.files import line_sources as _line_sources

    lines_in = np.array([[0, 1], [1, 2], [5, 0]])
    # [0, 1] split at 7 and 8 (inserted points), [1, 2] kept, [5, 0] split at 9
    lines_out = np.array([[0, 7], [1, 2], [0, 9], [7, 8], [8, 1], [5, 9]])
    assert _line_sources(lines_in, lines_out, None).tolist() == [0, 1, 2, 0, 0, 2]
    assert _line_sources(lines_in, np.array([[3, 4]]), None).tolist() == [-1]


def test_companion_names():
    assert triangle_format.companion("dir/A.1.ele", ".poly") == Path("dir/A.1.poly")
    assert triangle_format.companion("B.ELE", ".node") == Path("B.node")


def test_any_name_with_the_triangle_format(tmp_path):
    """--input-format / --mesh-format triangle: the named file is the .ele, NAME.node beside it."""
    pts, tris = meshgen.random_delaunay(10, seed=7)
    write_mesh(tmp_path / "m.txt", pts, tris, file_format="triangle")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["m.txt", "m.txt.node"]
    back = read_mesh(tmp_path / "m.txt", file_format="triangle")
    assert back.points.tobytes() == pts.tobytes() and np.array_equal(back.triangles, tris)
    assert run("verify", "--input-format", "triangle", tmp_path / "m.txt")[0] == 0


# ---------------------------------------------------------------------------
# Random files in the format's freedoms, against the arrays written and triangle.load

from hypothesis import given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

_FLOATS = st.floats(allow_nan=False, allow_infinity=False, width=64)
_SPACES = st.sampled_from([" ", "  ", "\t", " \t "])


@st.composite
def triangle_files(draw):
    """A .node/.ele/.poly set written with random numbering base, spacing, comments, blank lines,
    CRLF line ends and number spellings, and the arrays it must read as."""
    n = draw(st.integers(3, 12))
    points = np.array(draw(st.lists(st.tuples(_FLOATS, _FLOATS), min_size=n, max_size=n)))
    m = draw(st.integers(0, 8))
    tris = np.array(
        draw(st.lists(st.tuples(*[st.integers(0, n - 1)] * 3), min_size=m, max_size=m)), dtype=np.int64
    ).reshape(-1, 3)
    k = draw(st.integers(0, 5))
    segs = np.array(
        draw(st.lists(st.tuples(st.integers(0, n - 1), st.integers(0, n - 1)), min_size=k, max_size=k)), dtype=np.int64
    ).reshape(-1, 2)
    base = draw(st.sampled_from([0, 1]))
    n_attr = draw(st.integers(0, 2))
    attrs = np.array(draw(st.lists(_FLOATS, min_size=n * n_attr, max_size=n * n_attr))).reshape(n, n_attr)
    markers = draw(st.booleans())
    vmark = np.array(draw(st.lists(st.integers(-3, 200), min_size=n, max_size=n)))
    eol = draw(st.sampled_from(["\n", "\r\n"]))

    def spell(x: float) -> str:
        return draw(st.sampled_from([repr(x), f"{x:.17g}", f"{x:.17e}"]))

    def line(fields) -> str:
        sep = draw(_SPACES)
        text = draw(st.sampled_from(["", " ", "\t"])) + sep.join(fields)
        if draw(st.integers(0, 4)) == 0:
            text += draw(_SPACES) + "# " + draw(st.text("ab #1.", max_size=6))
        blank = draw(st.sampled_from(["", "", eol, "# comment" + eol]))
        return blank + text + eol

    node = line([str(n), "2", str(n_attr), str(int(markers))]) + "".join(
        line([str(i + base), spell(x), spell(y), *map(spell, attrs[i].tolist()), *([str(vmark[i])] if markers else [])])
        for i, (x, y) in enumerate(points.tolist())
    )
    ele = line([str(m), "3", "0"]) + "".join(
        line([str(i + base), *(str(v + base) for v in t)]) for i, t in enumerate(tris.tolist())
    )
    poly = (
        line(["0", "2", "0", "0"])
        + line([str(k), "0"])
        + "".join(line([str(i + base), str(a + base), str(b + base)]) for i, (a, b) in enumerate(segs.tolist()))
        + line(["0"])
    )
    return {"node": node, "ele": ele, "poly": poly}, points, tris, segs, attrs, (vmark if markers else None)


@settings(max_examples=60)
@given(case=triangle_files())
def test_random_files_read_as_written_and_as_triangle_load_reads_them(tmp_path_factory, case):
    texts, points, tris, segs, attrs, markers = case
    directory = tmp_path_factory.mktemp("tri")
    for ext, text in texts.items():
        (directory / f"r.{ext}").write_bytes(text.encode())
    mesh = read_mesh(directory / "r.ele")
    assert mesh.points.tobytes() == points.tobytes()
    assert np.array_equal(mesh.triangles, tris) and np.array_equal(mesh.lines, segs)
    for i in range(attrs.shape[1]):
        assert mesh.point_data[f"triangle:attribute_{i}"].tobytes() == attrs[:, i].tobytes()
    assert (markers is None) == ("triangle:marker" not in mesh.point_data)
    if markers is not None:
        assert np.array_equal(mesh.point_data["triangle:marker"], markers)
    ref = triangle.load(str(directory), "r")
    assert ref["vertices"].tobytes() == points.tobytes()
    if len(tris):
        assert np.array_equal(ref["triangles"], tris)


def test_a_failed_rename_leaves_no_temporary_files(tmp_path, monkeypatch):
    """Each file is renamed over its target, the .ele last; a failed rename is a WriteError and
    removes every temporary file not yet renamed (the .ele keeps its old content)."""
    from delcheck import io as dio

    pts, tris = meshgen.random_delaunay(10, seed=8)
    write_mesh(tmp_path / "a.ele", pts, tris, lines=np.array([[0, 1]]))
    old_ele = (tmp_path / "a.ele").read_bytes()
    real = os.replace

    def fail_on_ele(src, dst):
        if str(dst).endswith(".ele"):
            raise PermissionError(13, "Permission denied")
        return real(src, dst)

    monkeypatch.setattr(dio.os, "replace", fail_on_ele)
    with pytest.raises(WriteError, match="a.ele: Permission denied"):
        write_mesh(tmp_path / "a.ele", pts[::-1].copy(), tris, lines=np.array([[0, 1]]))
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.ele", "a.node", "a.poly"]
    assert (tmp_path / "a.ele").read_bytes() == old_ele


def test_repair_carries_segment_markers_onto_split_pieces(tmp_path):
    """An unused vertex on a boundary segment is inserted in constrained mode, splitting the
    segment; each output segment takes the marker of the input segment that contains it,
    found here geometrically (exact orientation and betweenness)."""
    node = "6 2 0 1\n1 0 0 1\n2 4 0 1\n3 4 4 1\n4 0 4 1\n5 1 0 0\n6 3 0 0\n"
    ele = "2 3 0\n1 1 2 3\n2 1 3 4\n"
    poly = "0 2 0 0\n4 1\n1 1 2 5\n2 2 3 6\n3 3 4 7\n4 4 1 8\n0\n"
    write_set(tmp_path, "s", node=node, ele=ele, poly=poly)
    code, out, err = run("repair", "--constrained", "--format", "json", tmp_path / "s.ele", tmp_path / "o.ele")
    assert code == 0 and json.loads(out)["inserted_points"] == 2
    before, after = triangle.load(str(tmp_path), "s"), triangle.load(str(tmp_path), "o")
    pts = after["vertices"]

    def containing(a, b):
        for (p, q), marker in zip(before["segments"].tolist(), before["segment_markers"][:, 0].tolist()):
            inside = [
                oracle.orient(pts[p], pts[q], pts[v]) == 0
                and min(pts[p][0], pts[q][0]) <= pts[v][0] <= max(pts[p][0], pts[q][0])
                and min(pts[p][1], pts[q][1]) <= pts[v][1] <= max(pts[p][1], pts[q][1])
                for v in (a, b)
            ]
            if all(inside):
                return marker
        return None

    got = after["segment_markers"][:, 0].tolist()
    assert len(got) == 6 and got == [containing(a, b) for a, b in after["segments"].tolist()]
