"""Configuration: [tool.delcheck] / delcheck.toml found upwards, per-file globs, precedence, errors."""

import json

import meshgen
import numpy as np
import pytest
from click.testing import CliRunner

from delcheck.cli import main
from delcheck.config import find_config, load_config


def run(*args):
    result = CliRunner().invoke(main, list(map(str, args)), catch_exceptions=False)
    return result.exit_code, result.stdout, result.stderr


def doc_of(*args):
    code, out, err = run("verify", "--format", "json", *args)
    docs = [json.loads(line) for line in out.splitlines()]
    return code, docs, err


@pytest.fixture
def project(tmp_path, monkeypatch):
    """A project directory (the working directory is a subdirectory of it) with two meshes.

    ``l.obj``: an L-shaped Delaunay mesh from Triangle, constrained Delaunay
    of its domain but not the Delaunay triangulation of its points (exit 1
    by default, 0 with --constrained); ``cw.obj``: a Delaunay mesh written
    clockwise (a reoriented_triangles warning, exit 0).
    """
    pts, tris, _ = meshgen.l_shape()
    (tmp_path / "domains").mkdir()
    meshgen.write(tmp_path / "domains" / "l.obj", pts, tris, "obj")
    p2, t2 = meshgen.random_delaunay(20, seed=7)
    meshgen.write(tmp_path / "cw.obj", p2, t2[:, ::-1], "obj")
    work = tmp_path / "sub" / "dir"
    work.mkdir(parents=True)
    monkeypatch.chdir(work)
    return tmp_path


def test_defaults_without_any_file(project):
    code, (d,), _ = doc_of(project / "domains" / "l.obj")
    assert code == 1 and d["mode"] == "delaunay"


def test_pyproject_found_upwards_and_flags_override_it(project):
    (project / "pyproject.toml").write_text("[project]\nname = 'x'\n\n[tool.delcheck]\nconstrained = true\n")
    assert find_config() == project / "pyproject.toml"
    code, (d,), _ = doc_of(project / "domains" / "l.obj")
    assert code == 0 and d["mode"] == "constrained"
    code, (d,), _ = doc_of("--no-constrained", project / "domains" / "l.obj")
    assert code == 1 and d["mode"] == "delaunay"
    code, (d,), _ = doc_of("--isolated", project / "domains" / "l.obj")
    assert code == 1 and d["mode"] == "delaunay"


def test_delcheck_toml_wins_and_a_pyproject_without_the_table_is_passed_over(project):
    (project / "delcheck.toml").write_text("tolerance = 0.5\n")
    (project / "sub" / "pyproject.toml").write_text("[project]\nname = 'x'\n")
    assert find_config() == project / "delcheck.toml"
    (project / "pyproject.toml").write_text("[tool.delcheck]\ntolerance = 2.0\n")
    assert find_config() == project / "delcheck.toml"  # delcheck.toml first in its directory
    code, (d,), _ = doc_of(project / "cw.obj")
    assert d["tolerance_deg"] == 0.5
    code, (d,), _ = doc_of("--tolerance", 3, project / "cw.obj")
    assert d["tolerance_deg"] == 3.0
    code, (d,), _ = doc_of("--config", project / "pyproject.toml", project / "cw.obj")
    assert d["tolerance_deg"] == 2.0


def test_per_file_globs_override_the_top_level_in_order(project):
    (project / "pyproject.toml").write_text(
        "[tool.delcheck]\nconstrained = false\nignore = []\n\n"
        '[tool.delcheck.per-file."domains/*.obj"]\nconstrained = true\n\n'
        '[tool.delcheck.per-file."*.obj"]\nignore = ["reoriented_triangles"]\n'
    )
    code, (l, cw), _ = doc_of(project / "domains" / "l.obj", project / "cw.obj")
    assert code == 0
    assert l["mode"] == "constrained" and cw["mode"] == "delaunay"
    assert cw["findings"] == []  # ignored: the check still reoriented them
    code, (cw,), _ = doc_of("--isolated", project / "cw.obj")
    assert [f["code"] for f in cw["findings"]] == ["reoriented_triangles"]


def test_per_file_globs_match_a_url_as_given(project):
    (project / "delcheck.toml").write_text('[per-file."s3://lidar/*.ply"]\nconstrained = true\n')
    config = load_config(project / "delcheck.toml")
    assert config.for_file("s3://lidar/tiles/a.ply") == {"constrained": True}
    assert config.for_file("s3://other/a.ply") == {} and config.for_file("lidar/a.ply") == {}


def test_select_and_ignore_never_change_the_verdict(project):
    (project / "delcheck.toml").write_text('select = ["unused_points"]\n')
    code, (d,), _ = doc_of(project / "domains" / "l.obj")
    assert code == 1 and d["delaunay"] is False and d["findings"] == []  # boundary_not_convex_hull not selected


def test_quality_gates_from_the_file(project):
    (project / "delcheck.toml").write_text("min-angle = 20\n")
    code, (d,), _ = doc_of(project / "cw.obj")
    assert code == 1 and d["quality"]["gates"]["min_angle_deg"] == 20
    code, (d,), _ = doc_of("--min-angle", 0.001, project / "cw.obj")
    assert code == 0 and d["quality"]["gates"]["min_angle_deg"] == 0.001


@pytest.mark.parametrize(
    "name, body, where",
    [
        ("pyproject.toml", "[tool.delcheck]\nconstraind = true\n", "unknown key 'constraind'"),
        ("pyproject.toml", "[tool.delcheck]\ntolerance = -1\n", "key 'tolerance': must be a number >= 0"),
        ("pyproject.toml", "[tool.delcheck]\nconstrained = 'yes'\n", "key 'constrained': must be true or false"),
        ("delcheck.toml", "min-angle = 70\n", "key 'min-angle'"),
        ("delcheck.toml", "ignore = ['no_such_code']\n", "key 'ignore': unknown finding code 'no_such_code'"),
        ("delcheck.toml", "[per-file.'*.obj']\nmerge_duplicates = true\n", '[per-file."*.obj"] unknown key'),
        ("delcheck.toml", "tolerance = [\n", "not valid TOML"),
        ("delcheck.toml", "conforming = 1\n", "key 'conforming': must be true or false"),
    ],
)
def test_bad_files_are_exit_2_naming_the_file_and_key(project, name, body, where):
    path = project / name
    path.write_text(body)
    code, out, err = run("verify", project / "cw.obj")
    assert code == 2 and out == ""
    assert len(err.splitlines()) == 1 and str(path) in err and where in err, err


def test_conforming_from_the_file_and_its_override(project):
    # One obtuse triangle: Delaunay, but its long edge is not Gabriel (the
    # opposite vertex is inside the diametral circle), so only conforming fails.
    meshgen.write(project / "obtuse.obj", np.array([[0.0, 0.0], [2.0, 0.0], [1.0, 0.25]]), np.array([[0, 1, 2]]), "obj")
    assert run("verify", project / "obtuse.obj")[0] == 0
    (project / "delcheck.toml").write_text("conforming = true\n")
    code, out, _ = run("verify", "--format", "json", project / "obtuse.obj")
    assert code == 1 and json.loads(out)["non_gabriel_boundary_edges"][0]["edge"] == [0, 1]
    assert run("verify", "--no-conforming", project / "obtuse.obj")[0] == 0


def test_conforming_false_is_accepted_and_a_missing_config_path_is_exit_2(project):
    (project / "delcheck.toml").write_text("conforming = false\n")
    assert load_config(project / "delcheck.toml").settings == {"conforming": False}
    assert run("verify", project / "cw.obj")[0] == 0
    code, out, err = run("verify", "--config", project / "nope.toml", project / "cw.obj")
    assert code == 2 and out == "" and "nope.toml" in err
    code, out, err = run("verify", "--config", project / "delcheck.toml", "--isolated", project / "cw.obj")
    assert code == 2 and out == ""
