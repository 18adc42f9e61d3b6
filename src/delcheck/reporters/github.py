"""GitHub Actions workflow commands: one annotation per finding, edge and failing triangle.

A mesh has no line numbers, so each message carries the ids, the location and
the measure. ``::error`` for what makes the exit code non-zero, ``::warning``
and ``::notice`` for warnings and infos; then one plain summary line per file.
See https://docs.github.com/actions/reference/workflow-commands-for-github-actions.

>>> from delcheck.report import Report
>>> print(render(Report(file="m.obj", valid=True, delaunay=True, interior_edges=3)))
m.obj: DELAUNAY: 0 non-Delaunay edges of 3 interior edges
"""

from __future__ import annotations

from ..errors import EXIT_CLEAN
from . import FileError, edge_text, failing_triangle_text, verdict_text

__all__ = ["render", "escape_data", "escape_property"]

_LEVEL = {"error": "error", "warning": "warning", "info": "notice"}


def escape_data(text: str) -> str:
    """Escape a workflow command's message (``%``, CR, LF)."""
    return text.replace("%", "%25").replace("\r", "%0D").replace("\n", "%0A")


def escape_property(text: str) -> str:
    """Escape a workflow command's property value (also ``:`` and ``,``)."""
    return escape_data(text).replace(":", "%3A").replace(",", "%2C")


def _command(level: str, file: str, title: str, message: str) -> str:
    return f"::{level} file={escape_property(file)},title={escape_property(title)}::{escape_data(message)}"


def render(outcome, *, max_rows: int = 20, quiet: int = 0) -> str:
    """The workflow commands and the summary line of one file's outcome.

    Parameters
    ----------
    outcome : Report or FileError
    max_rows : int
        Edge and triangle annotations per file at most (GitHub shows a few
        dozen per run); the summary line counts the rest.
    quiet : int
        1: only the summary line; 2: nothing for a clean file.

    Returns
    -------
    str
        Lines without a final newline (empty for nothing).
    """
    if isinstance(outcome, FileError):
        return _command("error", outcome.file, "delcheck: cannot check the file", outcome.message)
    report = outcome
    name = report.file or "<mesh>"
    if quiet >= 2 and report.exit_code == EXIT_CLEAN:
        return ""
    lines = []
    if not quiet:
        for f in report.findings:
            lines.append(_command(_LEVEL.get(f.severity, "notice"), name, f"delcheck {f.code}", f.message))
        for edge in report.non_delaunay_edges[:max_rows]:
            lines.append(_command("error", name, "delcheck non-Delaunay edge", edge_text(edge)))
        quality = report.quality
        if quality is not None and not quality.passed:
            from ..report import quality_gate_text

            gates = quality_gate_text(quality)
            for row in quality.failing[:max_rows]:
                lines.append(_command("error", name, "delcheck quality gate", failing_triangle_text(row, gates)))
    summary = f"{name}: {verdict_text(report)}"
    rest = max(0, len(report.non_delaunay_edges) - max_rows)
    if rest and not quiet:
        summary += f" ({rest} edges not annotated: use --format json for all)"
    lines.append(summary)
    return "\n".join(lines)
