"""The CI formats of `delcheck verify`: GitHub annotations, SARIF 2.1.0 (schema-validated) and JUnit XML."""

import json
import xml.etree.ElementTree as ET
from pathlib import Path

import meshgen
import oracle
import pytest
from click.testing import CliRunner

from delcheck.cli import main
from delcheck.reporters.github import escape_data, escape_property

SCHEMA = Path(__file__).parent / "fixtures" / "sarif" / "sarif-schema-2.1.0.json"


def run(*args, env=None):
    result = CliRunner(env=env).invoke(main, list(map(str, args)), catch_exceptions=False)
    return result.exit_code, result.stdout, result.stderr


@pytest.fixture
def meshes(tmp_path):
    """A Delaunay file, a non-Delaunay one (with the oracle's edges), an invalid one and a missing one."""
    pts, tris = meshgen.random_delaunay(30, seed=11)
    good = meshgen.write(tmp_path / "good.obj", pts, tris, "obj")
    flipped = meshgen.perturbed(pts, tris, 4, seed=11)
    bad = meshgen.write(tmp_path / "bad.obj", pts, flipped, "obj")
    edges = [list(e) for e, _ in oracle.non_delaunay_edges(pts, flipped)]
    invalid = tmp_path / "invalid.obj"
    invalid.write_text("v 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\n")  # one zero-area triangle
    return {"good": good, "bad": bad, "invalid": invalid, "missing": tmp_path / "missing.obj", "edges": edges}


def test_github_annotations_per_edge_and_a_summary_per_file(meshes):
    code, out, err = run("verify", "--format", "github", meshes["good"], meshes["bad"])
    assert code == 1
    lines = out.splitlines()
    edge_lines = [line for line in lines if line.startswith("::error file=") and "non-Delaunay edge" in line]
    assert len(edge_lines) == len(meshes["edges"]) > 0
    for line, (i, j) in zip(edge_lines, meshes["edges"]):
        assert line.startswith(f"::error file={escape_property(str(meshes['bad']))},title=")
        assert f"edge {i}-{j} is not Delaunay" in line and "angles exceed 180 deg by" in line and " at (" in line
    assert any(line.startswith(f"{meshes['good']}: DELAUNAY: 0 non-Delaunay edges") for line in lines)
    assert any(line.startswith(f"{meshes['bad']}: NOT DELAUNAY: {len(meshes['edges'])} non-Delaunay") for line in lines)


def test_github_is_the_default_under_github_actions(meshes):
    code, out, _ = run("verify", meshes["bad"], env={"GITHUB_ACTIONS": "true"})
    assert code == 1 and out.startswith("::error file=")
    code, out, _ = run("verify", "--format", "text", meshes["bad"], env={"GITHUB_ACTIONS": "true"})
    assert code == 1 and "::error" not in out and "NOT DELAUNAY" in out


def test_github_errors_findings_and_max_rows(meshes):
    code, out, err = run("verify", "--format", "github", meshes["invalid"], meshes["missing"])
    assert code == 3  # the worst of 3 (not a valid triangulation) and 2 (unreadable)
    lines = out.splitlines()
    assert any(
        line.startswith(f"::error file={escape_property(str(meshes['invalid']))},title=delcheck zero_area_triangles::")
        for line in lines
    )
    assert any(line.startswith(f"{meshes['invalid']}: NOT A VALID TRIANGULATION") for line in lines)
    assert any(line.startswith(f"::error file={escape_property(str(meshes['missing']))},") for line in lines)
    assert len(err.strip().splitlines()) == 2  # stderr keeps its one line per failed file
    code, out, _ = run("verify", "--format", "github", "--max-rows", 1, meshes["bad"])
    assert sum("title=delcheck non-Delaunay edge::" in line for line in out.splitlines()) == 1
    assert f"({len(meshes['edges']) - 1} edges not annotated" in out


def test_github_escaping():
    assert escape_data("50% a\nb\r") == "50%25 a%0Ab%0D"
    assert escape_property("C:\\m,1.obj") == "C%3A\\m%2C1.obj"


def _validator():
    jsonschema = pytest.importorskip("jsonschema")
    schema = json.loads(SCHEMA.read_text())
    cls = jsonschema.validators.validator_for(schema)
    cls.check_schema(schema)
    return cls(schema, format_checker=cls.FORMAT_CHECKER)


def test_sarif_is_valid_against_the_schema_and_names_every_edge(meshes, tmp_path):
    validator = _validator()
    code, out, _ = run(
        "verify",
        "--format",
        "sarif",
        "--min-angle",
        10,
        meshes["good"],
        meshes["bad"],
        meshes["invalid"],
        meshes["missing"],
    )
    assert code == 3
    log = json.loads(out)
    errors = sorted(validator.iter_errors(log), key=str)
    assert not errors, errors[0]
    assert log["version"] == "2.1.0" and len(log["runs"]) == 1
    run_ = log["runs"][0]
    rules = [rule["id"] for rule in run_["tool"]["driver"]["rules"]]
    assert len(rules) == len(set(rules))
    assert {"non_delaunay_edge", "quality_gate", "zero_area_triangles", "reoriented_triangles"} <= set(rules)
    for result in run_["results"]:
        assert rules[result["ruleIndex"]] == result["ruleId"]
    edges = [r for r in run_["results"] if r["ruleId"] == "non_delaunay_edge"]
    assert [r["properties"]["edge"] for r in edges] == meshes["edges"]
    for r in edges:
        i, j = r["properties"]["edge"]
        names = [loc["name"] for loc in r["locations"][0]["logicalLocations"]]
        assert names[0] == f"edge {i}-{j}" and f"vertex {i}" in names
        assert r["locations"][0]["physicalLocation"]["artifactLocation"]["uri"].endswith("bad.obj")
        assert len(r["properties"]["location"]) == 2 and r["level"] == "error"
    assert any(r["ruleId"] == "zero_area_triangles" for r in run_["results"])
    assert any(r["ruleId"] == "unreadable_file" for r in run_["results"])
    assert run_["invocations"][0]["exitCode"] == 3


def test_sarif_of_a_clean_run_has_no_results(meshes):
    validator = _validator()
    code, out, _ = run("verify", "--format", "sarif", meshes["good"])
    assert code == 0
    log = json.loads(out)
    validator.validate(log)
    assert log["runs"][0]["results"] == []
    # The schema does reject what is not SARIF: a result without a message, a made-up level.
    broken = json.loads(out)
    broken["runs"][0]["results"] = [{"ruleId": "non_delaunay_edge", "level": "fatal"}]
    assert len(list(validator.iter_errors(broken))) >= 2


def test_junit_one_testcase_per_file(meshes):
    code, out, err = run(
        "verify", "--format", "junit", meshes["good"], meshes["bad"], meshes["invalid"], meshes["missing"]
    )
    assert code == 3
    root = ET.fromstring(out.encode())
    assert root.tag == "testsuites"
    (suite,) = root.findall("testsuite")
    cases = suite.findall("testcase")
    assert [c.get("name") for c in cases] == [str(meshes[k]) for k in ("good", "bad", "invalid", "missing")]
    assert (suite.get("tests"), suite.get("failures"), suite.get("errors")) == ("4", "2", "1")
    assert root.get("tests") == "4" and root.get("failures") == "2" and root.get("errors") == "1"
    good, bad, invalid, missing = cases
    assert list(good) == []
    (failure,) = bad.findall("failure")
    assert failure.get("message").startswith(f"NOT DELAUNAY: {len(meshes['edges'])} non-Delaunay edges")
    for i, j in meshes["edges"]:
        assert f"edge {i}-{j} is not Delaunay" in failure.text
    (failure,) = invalid.findall("failure")
    assert failure.get("type") == "invalid" and "zero_area_triangles" in failure.text
    (error,) = missing.findall("error")
    assert error.get("type") == "unreadable"
    assert all(float(c.get("time")) >= 0 for c in cases)
