"""JUnit XML for GitLab, Jenkins and Azure: one test case per file.

A non-Delaunay or invalid file, or one failing a quality gate, is a
``<failure>`` whose message is its verdict and whose text lists its findings,
edges and triangles; a file that could not be read or checked is an
``<error>``.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET

from ..errors import EXIT_CLEAN, EXIT_USAGE
from . import FileError, edge_text, failing_triangle_text, verdict_text

__all__ = ["render"]


def _details(report, max_rows: int) -> str:
    lines = [f"[{f.severity}] {f.code}: {f.message}" for f in report.findings]
    lines += [edge_text(e) for e in report.non_delaunay_edges[:max_rows]]
    rest = len(report.non_delaunay_edges) - max_rows
    if rest > 0:
        lines.append(f"... and {rest} more non-Delaunay edges")
    quality = report.quality
    if quality is not None and not quality.passed:
        from ..report import quality_gate_text

        gates = quality_gate_text(quality)
        lines += [failing_triangle_text(row, gates) for row in quality.failing]
    return "\n".join(lines)


def render(outcomes, *, max_rows: int = 100) -> str:
    """The JUnit XML document of every file's outcome.

    Parameters
    ----------
    outcomes : iterable of Report or FileError
    max_rows : int
        Non-Delaunay edges listed per failure at most.

    Returns
    -------
    str
        An XML document with a ``<testsuites>`` root holding one ``<testsuite>``.
    """
    outcomes = list(outcomes)
    suite = ET.Element("testsuite", name="delcheck verify")
    failures = errors = 0
    total_time = 0.0
    for outcome in outcomes:
        seconds = 0.0 if isinstance(outcome, FileError) else outcome.seconds
        total_time += seconds
        case = ET.SubElement(
            suite, "testcase", classname="delcheck.verify", name=outcome.file or "<mesh>", time=f"{seconds:.6f}"
        )
        if isinstance(outcome, FileError):
            errors += 1
            error = ET.SubElement(
                case,
                "error",
                message=outcome.message,
                type="unreadable" if outcome.exit_code == EXIT_USAGE else "internal",
            )
            error.text = outcome.message
        elif outcome.exit_code != EXIT_CLEAN:
            failures += 1
            kind = "invalid" if not outcome.valid else "quality_gate" if outcome.delaunay else "not_delaunay"
            failure = ET.SubElement(case, "failure", message=verdict_text(outcome), type=kind)
            failure.text = _details(outcome, max_rows)
    counts = {
        "tests": str(len(outcomes)),
        "failures": str(failures),
        "errors": str(errors),
        "time": f"{total_time:.6f}",
    }
    suite.attrib.update(counts)
    root = ET.Element("testsuites", {"name": "delcheck", **counts})
    root.append(suite)
    ET.indent(root)
    return ET.tostring(root, encoding="unicode", xml_declaration=True)
