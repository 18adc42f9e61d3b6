"""Reports: the result of a check, and rendering it as JSON or for people with rich.

The JSON fields are a contract for scripts; see the README. Rendering never
decides anything: it only shows what the checks found.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

from .engine import engine as _engine
from .errors import EXIT_CLEAN, EXIT_FINDINGS, EXIT_INVALID
from .findings import ERROR, Finding

if TYPE_CHECKING:  # pragma: no cover
    from ._star import StarReport

__all__ = ["Report", "render_json", "render_text", "render_star", "render_paper_star", "exit_code_of"]


@dataclass
class Report:
    """The verdict on one triangulation, with everything behind it.

    Attributes
    ----------
    file : str or None
    points, triangles : int
        Sizes of the input.
    mode : str
        ``"delaunay"``, ``"constrained"`` or ``"conforming"``.
    delaunay : bool
        The verdict in that mode.
    valid : bool
        The input is a valid triangulation (no error finding).
    non_delaunay_edges : list of dict
        ``{"edge": [i, j], "opposite": [k, l], "angle_excess_deg": x, "location": [x, y]}``
        with ``i < j``, sorted by edge.
    unused_points : list of int
    duplicate_points : list of list of int
        ``[copy, vertex]`` for each unused vertex whose coordinates repeat
        those of ``vertex``, which stands for it (finding ``duplicate_points``).
    boundary_is_convex_hull : bool
    cocircular_edges : int
        Interior edges whose four points are exactly cocircular (Delaunay).
    non_gabriel_boundary_edges : list of dict
        ``mode="conforming"``: ``{"edge": [i, j], "opposite": k, "angle_deg": x}``
        for each boundary edge whose opposite vertex ``k`` is strictly inside
        its diametral circle (angle ``x`` > 90 degrees at ``k``), sorted by edge.
    boundary_edges : int
        ``mode="conforming"``: boundary edges tested for the Gabriel property.
    findings : list of Finding
    quality : delcheck.quality.Quality or None
        Angles and the quality gates, when asked for (a failed gate is exit 1).
    engine : str
        ``"compiled"`` or ``"numpy"``: the kernels that ran (:mod:`delcheck.engine`).
    """

    file: str | None = None
    points: int = 0
    triangles: int = 0
    mode: str = "delaunay"
    projection: str = "2d"
    delaunay: bool = False
    valid: bool = False
    non_delaunay_edges: list[dict[str, Any]] = field(default_factory=list)
    unused_points: list[int] = field(default_factory=list)
    duplicate_points: list[list[int]] = field(default_factory=list)
    boundary_is_convex_hull: bool = False
    cocircular_edges: int = 0
    interior_edges: int = 0
    constrained_edges: int = 0
    missing_constraints: list[list[int]] = field(default_factory=list)
    tolerance_deg: float | None = None
    tolerated_edges: int = 0
    non_gabriel_boundary_edges: list[dict[str, Any]] = field(default_factory=list)
    boundary_edges: int = 0
    findings: list[Finding] = field(default_factory=list)
    seconds: float = 0.0
    quality: Any = None
    engine: str = field(default_factory=_engine)

    @property
    def exit_code(self) -> int:
        """0 Delaunay, 1 valid but not Delaunay, 3 not a valid triangulation."""
        return exit_code_of(self)

    def to_dict(self) -> dict[str, Any]:
        """The JSON object of ``--format json``.

        >>> sorted(Report(file="m.obj").to_dict())[:4]
        ['boundary_edges', 'boundary_is_convex_hull', 'cocircular_edges', 'constrained_edges']
        """
        return {
            "file": self.file,
            "points": self.points,
            "triangles": self.triangles,
            "mode": self.mode,
            "projection": self.projection,
            "valid": self.valid,
            "delaunay": self.delaunay,
            "exit_code": self.exit_code,
            "non_delaunay_edges": self.non_delaunay_edges,
            "unused_points": self.unused_points,
            "duplicate_points": self.duplicate_points,
            "boundary_is_convex_hull": self.boundary_is_convex_hull,
            "cocircular_edges": self.cocircular_edges,
            "interior_edges": self.interior_edges,
            "constrained_edges": self.constrained_edges,
            "missing_constraints": self.missing_constraints,
            "tolerance_deg": self.tolerance_deg,
            "tolerated_edges": self.tolerated_edges,
            "non_gabriel_boundary_edges": self.non_gabriel_boundary_edges,
            "boundary_edges": self.boundary_edges,
            "findings": [f.to_dict() for f in self.findings],
            "seconds": round(self.seconds, 6),
            **({"quality": self.quality.to_dict()} if self.quality is not None else {}),
            "engine": self.engine,
        }


def exit_code_of(report: Report) -> int:
    if not report.valid or any(f.severity == ERROR for f in report.findings):
        return EXIT_INVALID
    if report.quality is not None and not report.quality.passed:
        return EXIT_FINDINGS  # a failed quality gate is a finding too
    return EXIT_CLEAN if report.delaunay else EXIT_FINDINGS


def render_json(report: Report) -> str:
    """One line of JSON (so several reports form JSON Lines)."""
    return json.dumps(report.to_dict(), separators=(",", ":"), allow_nan=False)


_SEVERITY_STYLE = {"error": "bold red", "warning": "yellow", "info": "cyan"}


def render_text(report: Report, console, *, max_rows: int = 20, quiet: int = 0) -> None:
    """Print a summary and a table of non-Delaunay edges on a rich ``console``.

    Parameters
    ----------
    report : Report
    console : rich.console.Console
        Colour is the caller's choice (``--color``).
    max_rows : int
        Longer edge tables are truncated, with a count of the rest.
    quiet : int
        1: only the verdict line; 2: nothing at all for a report with exit code 0.
    """
    from rich.text import Text

    if quiet >= 2 and report.exit_code == EXIT_CLEAN:
        return
    name = report.file or "<mesh>"
    if not report.valid:
        verdict = Text("NOT A VALID TRIANGULATION", style="bold red")
    elif report.delaunay:
        verdict = Text("DELAUNAY", style="bold green")
    else:
        verdict = Text("NOT DELAUNAY", style="bold red")
    if report.valid and report.quality is not None and not report.quality.passed:
        verdict.append(", QUALITY GATE FAILED", style="bold red")
    mode = {"constrained": "constrained Delaunay", "conforming": "conforming Delaunay"}.get(report.mode, "Delaunay")
    header = Text.assemble((name, "bold"), ": ", verdict)
    header.append(f"  ({mode} check, {report.points} points, {report.triangles} triangles, engine: {report.engine})")
    console.print(header)
    if quiet:
        return
    paper = any(f.code == "method_paper" for f in report.findings)
    if report.valid and paper:
        # The paper's method tests boundary edges too, and never computes cocircularity.
        boundary = sum(1 for row in report.non_delaunay_edges if len(row["opposite"]) == 1)
        interior = len(report.non_delaunay_edges) - boundary
        n_boundary = 3 * report.triangles - 2 * report.interior_edges
        lines = [
            f"flagged by the paper's method: {interior} of {report.interior_edges} interior edges, "
            f"{boundary} of {n_boundary} boundary edges",
            f"boundary is the convex hull: {'yes' if report.boundary_is_convex_hull else 'no'}",
            f"unused points: {len(report.unused_points)}",
        ]
        for line in lines:
            console.print("  " + line)
    elif report.valid:
        lines = [
            f"non-Delaunay edges: {len(report.non_delaunay_edges)} of {report.interior_edges} interior edges checked",
            f"cocircular edges (Delaunay): {report.cocircular_edges}",
            f"boundary is the convex hull: {'yes' if report.boundary_is_convex_hull else 'no'}",
            f"unused points: {len(report.unused_points)}",
        ]
        if report.duplicate_points:
            lines.append(f"repeated points (unused copies, covered): {len(report.duplicate_points)}")
        if report.mode == "constrained":
            lines.append(f"constrained edges (fixed): {report.constrained_edges}")
        if report.mode == "conforming":
            lines.append(f"constraint edges (checked too): {report.constrained_edges}")
            lines.append(
                f"non-Gabriel boundary edges: {len(report.non_gabriel_boundary_edges)} "
                f"of {report.boundary_edges} boundary edges"
            )
        for line in lines:
            console.print("  " + line)
    for f in report.findings:
        console.print(
            Text.assemble("  ", (f"{f.severity}", _SEVERITY_STYLE.get(f.severity, "")), f" [{f.code}] {f.message}")
        )
    if report.non_delaunay_edges:
        table = _table(
            ("edge", "opposite", "angle excess (deg)", "location (x, y)"),
            "Non-Delaunay edges (flagged by the paper's method)" if paper else "Non-Delaunay edges",
        )
        for row in report.non_delaunay_edges[:max_rows]:
            x, y = row["location"]
            table.add_row(
                f"{row['edge'][0]}-{row['edge'][1]}",
                ", ".join(map(str, row["opposite"])),
                f"{row['angle_excess_deg']:.6g}",
                f"{x:.6g}, {y:.6g}",
            )
        console.print(table)
        rest = len(report.non_delaunay_edges) - max_rows
        if rest > 0:
            console.print(f"  ... and {rest} more (use --format json for all, or --max-rows)")
    if report.non_gabriel_boundary_edges:
        table = _table(("edge", "opposite", "angle at opposite (deg)"), "Non-Gabriel boundary edges")
        for row in report.non_gabriel_boundary_edges[:max_rows]:
            table.add_row(f"{row['edge'][0]}-{row['edge'][1]}", str(row["opposite"]), f"{row['angle_deg']:.6g}")
        console.print(table)
        rest = len(report.non_gabriel_boundary_edges) - max_rows
        if rest > 0:
            console.print(f"  ... and {rest} more (use --format json for all, or --max-rows)")
    if report.quality is not None:
        _render_quality(report.quality, console)


def _table(columns, title: str | None = None):
    """A rich table of right-aligned ``columns``, its title on the left.

    rich.table is imported here, so a report without a table never loads it.
    """
    from rich.table import Table

    table = Table(title=title, title_justify="left")
    for column in columns:
        table.add_column(column, justify="right")
    return table


def quality_gate_text(quality) -> str:
    """The gates of a :class:`delcheck.quality.Quality`, e.g. ``"min angle 20 deg"``, for messages."""
    gates = []
    if quality.min_angle_gate_deg is not None:
        gates.append(f"min angle {quality.min_angle_gate_deg:g} deg")
    if quality.max_radius_edge_ratio_gate is not None:
        gates.append(f"max radius-edge ratio {quality.max_radius_edge_ratio_gate:g}")
    return " and ".join(gates)


def _render_quality(quality, console) -> None:
    from rich.text import Text

    console.print(
        f"  quality: angles {quality.min_angle_deg:.6g} to {quality.max_angle_deg:.6g} deg, "
        f"worst radius-edge ratio {quality.max_radius_edge_ratio:.6g}"
    )
    bins = quality.to_dict()["min_angle_histogram"]["edges_deg"]
    console.print(
        "  minimum angles: " + ", ".join(f"{lo}-{hi} deg: {n}" for lo, hi, n in zip(bins, bins[1:], quality.histogram))
    )
    gates = quality_gate_text(quality)
    if not gates:
        return
    if quality.passed:
        console.print(Text.assemble("  quality gate (", gates, "): ", ("passed", "bold green")))
        return
    console.print(
        Text.assemble(
            "  quality gate (", gates, "): ", ("failed", "bold red"), f" by {quality.failing_count} triangles"
        )
    )
    table = _table(
        ("triangle", "vertices", "min angle (deg)", "radius-edge ratio", "location (x, y)"),
        "Worst triangles below the gate",
    )
    for row in quality.failing:
        x, y = row["location"]
        table.add_row(
            str(row["triangle"]),
            ", ".join(map(str, row["vertices"])),
            f"{row['min_angle_deg']:.6g}",
            f"{row['radius_edge_ratio']:.6g}",
            f"{x:.6g}, {y:.6g}",
        )
    console.print(table)
    rest = quality.failing_count - len(quality.failing)
    if rest > 0:
        console.print(f"  ... and {rest} more triangles below the gate")


def render_star(star: StarReport, console) -> None:
    """Print one vertex's star (a :class:`delcheck.StarReport`) as a table."""
    kind = "interior" if star.closed else "boundary"
    console.print(f"vertex {star.vertex} ({kind}), link counter-clockwise: " + " ".join(map(str, star.link)))
    table = _table(("edge", "verdict", "opposite", "angle excess (deg)"))
    for e in star.edges:
        if e.boundary:
            verdict = "boundary"
        else:
            verdict = "[red]not Delaunay[/red]" if not e.delaunay else "cocircular" if e.cocircular else "Delaunay"
        excess = "" if e.angle_excess_deg is None else f"{e.angle_excess_deg:.6g}"
        table.add_row(f"{e.edge[0]}-{e.edge[1]}", verdict, ", ".join(map(str, e.opposite)), excess)
    console.print(table)


def render_paper_star(info: dict, console) -> None:
    """Print one vertex's run of the paper's method (from :func:`delcheck.paper.inspect_paper_star`)
    beside the exact verdict on each edge of its star."""

    def ids(values):
        return " ".join(map(str, values)) if values else "none"

    kind = "interior" if info["closed"] else "boundary"
    console.print(f"vertex {info['vertex']} ({kind}), link counter-clockwise: " + ids(info["link"]))
    radius = "none (S' = S)" if info["radius"] is None else f"{info['radius']:.6g}"
    console.print(
        f"  paper's method: radius {info['radius_reading']}, step 2 {info['step2']}, hull {info['hull']}"
        + (" (this vertex is on the convex hull: not selected)" if info["hull_point"] else "")
    )
    for line in (
        f"Algorithm 1: r = {radius}; S' = {ids(info['candidates'])} ({info['outside_radius']} points outside r)",
        f"removed by the radius (link vertices outside r): {ids(info['removed_by_radius'])}",
        f"removed by step 2: {ids(info['removed_by_step2'])}",
        f"removed by step 3: {ids(info['removed_by_step3'])}",
        f"removed by the hull rule: {ids(info['removed_by_hull_rule'])}",
        f"S_t (returned, counter-clockwise): {ids(info['star'])}",
    ):
        console.print("  " + line)
    table = _table(("edge", "exact verdict", "paper, at this vertex", "paper, at the other end", "paper verdict"))
    for e in info["edges"]:
        if e["boundary"]:
            exact = "boundary"
        else:
            exact = "[red]not Delaunay[/red]" if not e["delaunay"] else "cocircular" if e["cocircular"] else "Delaunay"
        paper = (
            "not tested (hull rule)"
            if e["paper_untested"]
            else "[red]flagged[/red]"
            if e["paper_flagged"]
            else "accepted"
        )
        table.add_row(f"{e['edge'][0]}-{e['edge'][1]}", exact, e["paper_here"], e["paper_there"], paper)
    console.print(table)


def render_repair(summary, console) -> None:
    """Print what ``delcheck repair`` did: ``summary`` is the :class:`delcheck.RepairReport` of
    :func:`delcheck.repair_file` (not imported here: the results layer is below the files layer)."""
    from rich.text import Text

    result = summary.result
    target = "nothing written (dry run)" if summary.dry_run else f"wrote {summary.output}"
    verdict = Text("DELAUNAY", style="bold green") if summary.delaunay else Text("NOT DELAUNAY", style="bold red")
    console.print(Text.assemble((summary.file, "bold"), ": repaired, output is ", verdict, f"; {target}"))
    if result.rebuilt:
        console.print(f"  rebuilt from the points alone: {result.rebuild_reason}")
    for label, value in (
        ("flips", result.flips),
        ("points inserted", result.inserted_points),
        ("triangles added", result.triangles_added),
        ("edges changed", result.edges_changed),
        ("triangles unchanged", int(result.unchanged.sum())),
    ):
        console.print(f"  {label}: {value}")
    console.print(f"  time: {result.seconds:.3f} s (engine: {result.engine})")
    for f in summary.findings:
        console.print(
            Text.assemble(
                "  ", (f["severity"], _SEVERITY_STYLE.get(f["severity"], "")), f" [{f['code']}] {f['message']}"
            )
        )
