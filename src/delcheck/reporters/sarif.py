"""SARIF 2.1.0: one run, one rule per finding code and per kind of edge or triangle failure.

Results carry a physical location (the file; a mesh has no regions), logical
locations naming the vertex, edge and triangle ids, and the coordinates in
their properties. Validated against the OASIS schema in the tests.
"""

from __future__ import annotations

import json
import os
from pathlib import PurePath
from typing import Any
from urllib.parse import quote

from ..errors import EXIT_CLEAN, EXIT_FINDINGS, EXIT_INVALID
from . import FileError, edge_text, failing_triangle_text, verdict_text

__all__ = ["render", "RULES", "SCHEMA_URI"]

SCHEMA_URI = "https://docs.oasis-open.org/sarif/sarif/v2.1.0/errata01/os/schemas/sarif-schema-2.1.0.json"
_LEVEL = {"error": "error", "warning": "warning", "info": "note"}

# Rules of the failures that are not findings.
RULES = {
    "non_delaunay_edge": (
        "error",
        "an interior edge whose opposite vertex lies strictly inside the circumcircle across it",
    ),
    "quality_gate": (
        "error",
        "a triangle with an angle below --min-angle or a radius-edge ratio above --max-radius-edge-ratio",
    ),
    "unreadable_file": ("error", "a file that could not be read or checked"),
}


def _rules() -> list[dict]:
    from ..findings import FINDING_CODES

    rules = []
    for code, (severity, text) in {**FINDING_CODES, **RULES}.items():
        rules.append(
            {
                "id": code,
                "name": code,
                "shortDescription": {"text": text},
                "defaultConfiguration": {"level": _LEVEL.get(severity, severity)},
            }
        )
    return rules


def _uri(path: str) -> str:
    """A relative path as a URI reference (forward slashes, percent-encoded); an absolute one as file://."""
    if os.path.isabs(path):
        return PurePath(path).as_uri()
    return quote(PurePath(path).as_posix())


def _result(
    rule_index: dict, rule: str, level: str, text: str, file: str, logical: list[dict], properties: dict | None = None
) -> dict:
    if rule not in rule_index:  # a finding code newer than the catalogue
        rule_index[rule] = len(rule_index)
    location: dict[str, Any] = {"physicalLocation": {"artifactLocation": {"uri": _uri(file)}}}
    if logical:
        location["logicalLocations"] = logical
    result = {
        "ruleId": rule,
        "ruleIndex": rule_index[rule],
        "level": level,
        "message": {"text": text},
        "locations": [location],
    }
    if properties:
        result["properties"] = properties
    return result


def _element(kind: str, name: str, file: str) -> dict:
    return {"name": name, "fullyQualifiedName": f"{file}/{name}", "kind": kind}


def render(outcomes, *, tool_version: str, exit_code: int) -> str:
    """The SARIF log of every file's outcome.

    Parameters
    ----------
    outcomes : iterable of Report or FileError
    tool_version : str
        delcheck's version.
    exit_code : int
        The process's exit code, recorded in the run's invocation.

    Returns
    -------
    str
        One JSON document.
    """
    rules = _rules()
    rule_index = {rule["id"]: k for k, rule in enumerate(rules)}
    results, artifacts = [], []
    for outcome in outcomes:
        file = outcome.file or "<mesh>"
        artifacts.append({"location": {"uri": _uri(file)}})
        if isinstance(outcome, FileError):
            results.append(_result(rule_index, "unreadable_file", "error", outcome.message, file, []))
            continue
        report = outcome
        for f in report.findings:
            logical = [_element("element", f"vertex {v}", file) for v in f.vertices[:20]] + [
                _element("element", f"triangle {t}", file) for t in f.triangles[:20]
            ]
            results.append(
                _result(
                    rule_index,
                    f.code,
                    _LEVEL.get(f.severity, "note"),
                    f.message,
                    file,
                    logical,
                    {"count": f.count, "vertices": f.vertices, "triangles": f.triangles},
                )
            )
        for edge in report.non_delaunay_edges:
            i, j = edge["edge"]
            logical = [_element("element", f"edge {i}-{j}", file)] + [
                _element("element", f"vertex {v}", file) for v in [i, j, *edge["opposite"]]
            ]
            results.append(
                _result(
                    rule_index,
                    "non_delaunay_edge",
                    "error",
                    edge_text(edge),
                    file,
                    logical,
                    {
                        "edge": edge["edge"],
                        "opposite": edge["opposite"],
                        "angle_excess_deg": edge["angle_excess_deg"],
                        "location": edge["location"],
                    },
                )
            )
        quality = report.quality
        if quality is not None and not quality.passed:
            from ..report import quality_gate_text

            gates = quality_gate_text(quality)
            for row in quality.failing:
                logical = [_element("element", f"triangle {row['triangle']}", file)] + [
                    _element("element", f"vertex {v}", file) for v in row["vertices"]
                ]
                results.append(
                    _result(
                        rule_index, "quality_gate", "error", failing_triangle_text(row, gates), file, logical, dict(row)
                    )
                )
    for code in list(rule_index)[len(rules) :]:
        rules.append({"id": code, "name": code, "shortDescription": {"text": code}})
    summaries = [
        f"{o.file}: {o.message}" if isinstance(o, FileError) else f"{o.file}: {verdict_text(o)}" for o in outcomes
    ]
    log = {
        "$schema": SCHEMA_URI,
        "version": "2.1.0",
        "runs": [
            {
                "tool": {
                    "driver": {
                        "name": "delcheck",
                        "version": tool_version,
                        "semanticVersion": tool_version,
                        "rules": rules,
                    }
                },
                "invocations": [
                    {
                        "executionSuccessful": exit_code in (EXIT_CLEAN, EXIT_FINDINGS, EXIT_INVALID),
                        "exitCode": exit_code,
                        "toolExecutionNotifications": [{"message": {"text": s}, "level": "note"} for s in summaries],
                    }
                ],
                "artifacts": artifacts,
                "results": results,
            }
        ],
    }
    return json.dumps(log, indent=2, allow_nan=False)
