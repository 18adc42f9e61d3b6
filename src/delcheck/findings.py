"""Named findings: what the checks report, with the indices involved.

A finding has a stable ``code`` (scripts may match on it), a ``severity`` and
the 0-based vertex and triangle ids of the input it concerns.

Severities:

- ``"error"``: the input is not a valid triangulation (exit code 3).
- ``"warning"``: valid, but something a user should know, often what makes it
  non-Delaunay (unused points, a boundary that is not the convex hull), or a
  fix delcheck made (reoriented triangles, merged duplicates).
- ``"info"``: context, such as the projection of a height field to the plane.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

__all__ = ["Finding", "ERROR", "WARNING", "INFO"]

ERROR, WARNING, INFO = "error", "warning", "info"


def _ids(values) -> list[int]:
    return [int(v) for v in np.asarray(values, dtype=np.int64).reshape(-1)]


@dataclass(frozen=True)
class Finding:
    """One named result of a check.

    Attributes
    ----------
    code : str
        Stable identifier, e.g. ``"duplicate_points"``.
    severity : str
        ``"error"``, ``"warning"`` or ``"info"``.
    message : str
        One sentence for people.
    vertices : list of int
        Vertex ids involved (0-based, in the file's own vertex list).
    triangles : list of int
        Triangle ids involved (0-based, in the order of the file's triangle cells).
    count : int
        How many cases the finding covers (often ``len(vertices)`` or
        ``len(triangles)``, but e.g. the number of edges for edge findings).
    """

    code: str
    severity: str
    message: str
    vertices: list[int] = field(default_factory=list)
    triangles: list[int] = field(default_factory=list)
    count: int = 0

    @classmethod
    def make(cls, code: str, severity: str, message: str, *, vertices=(), triangles=(), count=None) -> Finding:
        """Build a finding from any integer arrays of ids.

        >>> Finding.make("unused_points", "warning", "2 points unused", vertices=[4, 7]).count
        2
        """
        v, t = _ids(vertices), _ids(triangles)
        return cls(code, severity, message, v, t, count if count is not None else max(len(v), len(t)))

    def to_dict(self) -> dict:
        return {
            "code": self.code,
            "severity": self.severity,
            "message": self.message,
            "count": self.count,
            "vertices": self.vertices,
            "triangles": self.triangles,
        }


# Every finding code delcheck reports, with its severity and what it means
# (the README's table): for --select/--ignore and the rules of SARIF output.
FINDING_CODES = {
    "nonfinite_coordinates": (ERROR, "NaN or infinite coordinates"),
    "index_out_of_range": (ERROR, "a triangle uses a vertex id outside the vertex list"),
    "repeated_index": (ERROR, "a triangle repeats a vertex"),
    "no_triangles": (ERROR, "no triangle cells"),
    "zero_area_triangles": (ERROR, "exactly collinear triangles"),
    "duplicate_points": (ERROR, "vertices with identical coordinates"),
    "non_manifold_edges": (ERROR, "edges used by more than two triangles"),
    "folded_edges": (ERROR, "two triangles on the same side of their shared edge"),
    "overlapping_triangles": (ERROR, "triangles covering the same area, or a vertex on another triangle's edge"),
    "invalid_constraints": (ERROR, "line cells with vertex ids out of range or repeated"),
    "reoriented_triangles": (WARNING, "clockwise triangles, reoriented"),
    "merged_duplicates": (WARNING, "vertices welded by --merge-duplicates"),
    "unused_points": (WARNING, "vertices no triangle uses: the triangulation does not cover the points"),
    "boundary_not_convex_hull": (WARNING, "the boundary is not the convex hull (holes or concavities)"),
    "constraint_not_in_mesh": (WARNING, "a line cell that is not an edge of the triangulation"),
    "ignored_cells": (WARNING, "cells other than triangles and lines, ignored"),
    "height_field": (INFO, "3D points with varying z, checked in the xy projection"),
    "tolerated_edges": (INFO, "non-Delaunay edges accepted by --tolerance"),
    "paper_boundary_edges": (INFO, "edges flagged by the paper's method that are boundary edges"),
    "method_paper": (INFO, "checked with the seed paper's Algorithms 1 and 2, not the exact test"),
    "paper_missing_edges": (INFO, "edges returned by the paper's getStar that are not edges of the mesh"),
}
