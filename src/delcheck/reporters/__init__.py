"""Renderers of CI formats: reports in, strings out (the library never prints).

One module per format: :mod:`.github` (GitHub Actions workflow commands),
:mod:`.sarif` (SARIF 2.1.0) and :mod:`.junit` (JUnit XML). Each takes the
outcome of every file: a :class:`delcheck.report.Report`, or a
:class:`FileError` for a file that could not be checked. The text and JSON
formats live in :mod:`delcheck.report`.
"""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ["FileError", "FORMATS", "edge_text", "failing_triangle_text"]

# The CI formats; "text" and "json" are delcheck.report's.
FORMATS = ("github", "sarif", "junit")


@dataclass(frozen=True)
class FileError:
    """A file that got no report: unreadable (exit 2), or an unexpected error (exit 4).

    Attributes
    ----------
    file : str
    message : str
        The one-line message also written to stderr.
    exit_code : int
    """

    file: str
    message: str
    exit_code: int


def edge_text(edge: dict) -> str:
    """One sentence on a non-Delaunay edge of a report: its ids, location and angle excess."""
    (i, j), opposite = edge["edge"], " and ".join(map(str, edge["opposite"]))
    x, y = edge["location"]
    return (
        f"edge {i}-{j} is not Delaunay: opposite vertices {opposite}, angles exceed 180 deg by "
        f"{edge['angle_excess_deg']:.6g} deg, at ({x:.9g}, {y:.9g})"
    )


def failing_triangle_text(row: dict, gates: str) -> str:
    """One sentence on a triangle below a quality gate (a row of ``Quality.failing``)."""
    x, y = row["location"]
    return (
        f"triangle {row['triangle']} (vertices {', '.join(map(str, row['vertices']))}) fails the quality gate "
        f"({gates}): min angle {row['min_angle_deg']:.6g} deg, radius-edge ratio "
        f"{row['radius_edge_ratio']:.6g}, at ({x:.9g}, {y:.9g})"
    )


def verdict_text(report) -> str:
    """The verdict of a report in words, with its counts."""
    if not report.valid:
        return "NOT A VALID TRIANGULATION"
    words = "DELAUNAY" if report.delaunay else "NOT DELAUNAY"
    words += f": {len(report.non_delaunay_edges)} non-Delaunay edges of {report.interior_edges} interior edges"
    if report.quality is not None and not report.quality.passed:
        words += f"; QUALITY GATE FAILED by {report.quality.failing_count} triangles"
    return words
