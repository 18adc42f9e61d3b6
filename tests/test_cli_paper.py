"""``delcheck verify --method paper`` and ``delcheck star --method paper``: readings, wording, JSON.

Expected edges come from the Fraction references of tests/test_paper.py and
from tests/oracle.py, never from delcheck itself.
"""

from __future__ import annotations

import json

import meshgen
import oracle
import pytest
from click.testing import CliRunner
from test_paper import ref_flagged, ref_hull_points, ref_star

from delcheck.cli import main


def run(*args):
    result = CliRunner().invoke(main, list(map(str, args)), catch_exceptions=False)
    return result.exit_code, result.stdout, result.stderr


@pytest.fixture(scope="module")
def mesh_file(tmp_path_factory):
    pts, tris = meshgen.random_delaunay(24, 41)
    tris = meshgen.perturbed(pts, tris, 3, 41)
    return meshgen.write(tmp_path_factory.mktemp("paper") / "m.obj", pts, tris, "obj"), pts, tris


@pytest.mark.parametrize(
    "options, reading",
    [
        ((), ("printed", "gabriel", "tested")),
        (("--paper-step2", "printed"), ("printed", "printed", "tested")),
        (("--paper-hull", "excluded", "--paper-radius", "all"), ("all", "gabriel", "excluded")),
        (
            ("--paper-radius", "prose", "--paper-step2", "printed", "--paper-hull", "excluded"),
            ("prose", "printed", "excluded"),
        ),
    ],
)
def test_verify_paper_readings_match_the_reference(mesh_file, options, reading):
    path, pts, tris = mesh_file
    code, out, err = run("verify", "--method", "paper", "--format", "json", *options, path)
    doc = json.loads(out)
    got = [tuple(e["edge"]) for e in doc["non_delaunay_edges"]]
    assert got == ref_flagged(pts, tris, *reading)
    assert code == (1 if got else 0) and err == ""
    radius, step2, hull = reading
    assert f"radius '{radius}', step 2 '{step2}', hull '{hull}'" in doc["findings"][-1]["message"]


def test_text_report_counts_boundary_edges_apart(mesh_file):
    path, pts, tris = mesh_file
    _, out, _ = run("verify", "--method", "paper", "--format", "json", "--paper-radius", "all", path)
    rows = [tuple(e["edge"]) for e in json.loads(out)["non_delaunay_edges"]]
    boundary = set(oracle.boundary_edges(tris))
    interior = set(oracle.interior_edges(tris))
    code, text, err = run("verify", "--method", "paper", "--paper-radius", "all", path)
    flagged_b = sum(1 for e in rows if e in boundary)
    assert flagged_b > 0, "the fixture should flag a boundary edge"
    line = (
        f"flagged by the paper's method: {len(rows) - flagged_b} of {len(interior)} interior edges, "
        f"{flagged_b} of {len(boundary)} boundary edges"
    )
    assert line in text and "cocircular" not in text and "Non-Delaunay edges (flagged by the paper's method)" in text
    _, exact_text, _ = run("verify", path)
    assert "cocircular edges (Delaunay)" in exact_text


def test_paper_options_need_method_paper(mesh_file):
    for command in ("verify", "star"):
        args = [command, "--paper-step2", "printed", mesh_file[0]] + (["0"] if command == "star" else [])
        code, out, err = run(*args)
        assert code == 2 and out == "" and "need --method paper" in err


@pytest.mark.parametrize(
    "options, reading",
    [
        ((), ("printed", "gabriel", "tested")),
        (
            ("--paper-step2", "printed", "--paper-hull", "excluded", "--paper-radius", "prose"),
            ("prose", "printed", "excluded"),
        ),
    ],
)
def test_star_method_paper_shows_each_step(mesh_file, options, reading):
    path, pts, tris = mesh_file
    radius, step2, hull = reading
    exact = {e for e, _ in oracle.non_delaunay_edges(pts, tris)}
    flagged = set(ref_flagged(pts, tris, *reading))
    on_hull = ref_hull_points(oracle.exact_points(pts), list(range(len(pts)))) if hull == "excluded" else set()
    for v in (0, 5, 11):
        code, out, err = run("star", "--method", "paper", "--format", "json", *options, path, v)
        doc = json.loads(out)
        S1, kept, after3, St = ref_star(pts, v, radius, step2=step2, hull=hull, on_hull=on_hull or None)
        assert doc["candidates"] == S1 and doc["star"] == St
        assert doc["removed_by_step2"] == sorted(set(S1) - set(kept))
        assert doc["removed_by_step3"] == sorted(set(kept) - set(after3))
        assert doc["removed_by_hull_rule"] == sorted(set(after3) - set(St))
        assert doc["removed_by_radius"] == [w for w in doc["link"] if w not in S1]
        star_edges = set()
        for e in doc["edges"]:
            key = tuple(sorted(e["edge"]))
            star_edges.add(key)
            assert e["delaunay"] == (key not in exact)  # the exact verdict beside the paper's
            assert e["paper_flagged"] == (key in flagged)
            assert e["paper_here"] == (
                "returned"
                if e["edge"][1] in St
                else "radius"
                if e["edge"][1] not in S1
                else "step 2"
                if e["edge"][1] not in kept
                else "step 3"
                if e["edge"][1] not in after3
                else "hull rule"
            )
        assert code == (1 if star_edges & flagged else 0) and err == ""
    code, text, _ = run("star", "--method", "paper", *options, path, 5)
    assert "Algorithm 1: r = " in text and "removed by step 2:" in text and "exact verdict" in text


def test_star_method_paper_bad_vertex(mesh_file):
    code, out, err = run("star", "--method", "paper", mesh_file[0], 999)
    assert code == 2 and out == "" and err.count("\n") == 1 and "999" in err


def test_star_method_paper_invalid_mesh(tmp_path):
    path = tmp_path / "flat.obj"
    path.write_text("v 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\n")
    code, out, err = run("star", "--method", "paper", path, 0)
    assert code == 3 and out == "" and err.count("\n") == 1 and "not a valid triangulation" in err
