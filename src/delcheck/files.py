"""Everything that takes a path: read a mesh file, verify or repair it, write the result.

The algorithm modules (:mod:`delcheck.check`, :mod:`delcheck._repair`) take
arrays only; this module reads files into them (:func:`delcheck.io.read_mesh`,
projected into the xy plane), and for a repair decides what is written back:
the cell data carried to unchanged triangles, the Gmsh variant and tags, and
a staged write renamed over the target only once the result passed its exact
self-check.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from . import check
from ._repair.result import RepairResult
from .errors import WriteError
from .io import StagedWrite, project_to_plane, read_mesh, write_mesh
from .report import Report

__all__ = ["verify_file", "load_mesh", "repair_file", "RepairReport"]


def verify_file(
    path,
    *,
    mode: str = "delaunay",
    merge_duplicates: bool = False,
    tolerance_deg: float | None = None,
    file_format: str | None = None,
    conforming: bool = False,
    quality: dict | None = None,
) -> Report:
    """Read a mesh file and :func:`~delcheck.check.verify` it.

    Parameters
    ----------
    path : str or os.PathLike
        Any format meshio reads. 3D points with varying z are a height field,
        checked in their xy projection.
    mode, merge_duplicates, tolerance_deg, conforming
        As for :func:`~delcheck.check.verify`.
    file_format : str, optional
        A meshio format name, instead of guessing from the extension.
    quality : dict, optional
        Keyword arguments of :func:`delcheck.quality.assess` (the gates,
        possibly none): the report of a valid mesh then has its ``quality``.

    Returns
    -------
    Report

    Raises
    ------
    delcheck.errors.ReadError
        When the file cannot be read as a mesh.
    """
    data = read_mesh(path, file_format=file_format)
    projection = project_to_plane(data.points)
    report = check.verify(
        projection.xy,
        data.triangles,
        data.lines,
        mode=mode,
        merge_duplicates=merge_duplicates,
        tolerance_deg=tolerance_deg,
        projection=projection.kind,
        file=str(path),
        conforming=conforming,
    )
    if data.ignored_cells:
        report.findings.insert(0, check.ignored_cells_finding(data.ignored_cells))
    if quality is not None and report.valid:
        from .quality import assess

        report.quality = assess(projection.xy, data.triangles, **quality)
    return report


def load_mesh(path, *, merge_duplicates: bool = False, file_format: str | None = None):
    """Read a mesh file and validate it, for commands that need the mesh itself.

    Returns
    -------
    mesh : Mesh or None
        The counter-clockwise triangulation in the xy plane; None when invalid.
    findings : list of Finding
        The validity findings (the errors, when ``mesh`` is None).
    """
    from .validity import validate

    data = read_mesh(path, file_format=file_format)
    validation = validate(project_to_plane(data.points).xy, data.triangles, merge_duplicates=merge_duplicates)
    return (validation.mesh if validation.valid else None), validation.findings


# ---------------------------------------------------------------------------
# What a repair writes back besides points and triangles


def carry_cell_data(data: dict, source: np.ndarray) -> dict:
    """Cell data for the output triangles: kept where a triangle is unchanged.

    A new or changed triangle has no input triangle to take data from: floats
    get NaN, signed integers -1, unsigned integers and booleans 0.
    """
    carried = {}
    kept = source >= 0
    for name, values in data.items():
        values = np.asarray(values)
        if values.dtype.kind == "f":
            fill = np.nan
        elif values.dtype.kind == "i":
            fill = -1
        else:
            fill = 0
        out = np.full((len(source),) + values.shape[1:], fill, dtype=values.dtype)
        out[kept] = values[source[kept]]
        carried[name] = out
    return carried


def line_sources(lines_in: np.ndarray, lines_out: np.ndarray, vertex_map: np.ndarray | None) -> np.ndarray:
    """For each output segment, the input segment it is or is a piece of (-1: none found).

    An output segment with the endpoints of an input segment is that segment.
    The others are pieces of an input segment split where a point was inserted
    on it: from one end of a segment missing from the output, the pieces are
    followed through inserted points (which no input segment ends at) to the
    other end. Vertices only: no coordinate is looked at.
    """
    source = np.full(len(lines_out), -1, dtype=np.int64)
    if not len(lines_in) or not len(lines_out):
        return source
    vm = np.arange(int(max(lines_in.max(), lines_out.max())) + 1) if vertex_map is None else vertex_map
    first: dict[tuple[int, int], int] = {}
    for i, (u, v) in enumerate(zip(vm[lines_in[:, 0]].tolist(), vm[lines_in[:, 1]].tolist())):
        first.setdefault((min(u, v), max(u, v)), i)
    out_index = {(min(u, v), max(u, v)): j for j, (u, v) in enumerate(lines_out.tolist())}
    ends = {v for key in first for v in key}
    pieces: dict[int, list[int]] = {}
    for key, j in out_index.items():
        if key in first:
            source[j] = first[key]
        else:
            for v in key:
                pieces.setdefault(v, []).append(j)
    for (p, q), i in first.items():
        if (p, q) in out_index:
            continue
        for j in pieces.get(p, []):
            path, at = [j], p
            while True:
                u, v = lines_out[path[-1]].tolist()
                at = v if u == at else u
                if at in ends or len(pieces.get(at, [])) != 2:
                    break
                path.append(next(k for k in pieces[at] if k != path[-1]))
            if at == q and all(source[k] < 0 for k in path):
                source[path] = i
                break
    return source


_GMSH_TAGS = ("gmsh:physical", "gmsh:geometrical")


def gmsh_tags_for_new_triangles(carried: dict, data: dict, source: np.ndarray) -> dict:
    """Gmsh's physical and geometrical tags of new triangles: the input's most common tag
    (the triangles fill the same region), not the -1 of :func:`carry_cell_data`, which is no
    Gmsh entity and which meshio's Gmsh 4.1 writer would take as the block's entity."""
    new = source < 0
    for key in _GMSH_TAGS:
        values = np.asarray(data.get(key, ()))
        if key not in carried or values.ndim != 1 or values.dtype.kind not in "iu" or not new.any():
            continue
        good = values[values >= 0]
        if len(good):
            unique, counts = np.unique(good, return_counts=True)
            carried[key][new] = unique[np.argmax(counts)]
    return carried


def gmsh_major_version(path) -> int | None:
    """The major version in a gmsh file's ``$MeshFormat`` header, if it has one."""
    try:
        with open(path, "rb") as f:
            head = f.read(256).split()
        return int(float(head[head.index(b"$MeshFormat") + 1]))
    except (OSError, ValueError, IndexError):
        return None


def _output_format(data, path, out, output_format: str | None) -> str | None:
    """The meshio format to write ``out`` in: ``output_format``, else guessed from the extension, except
    that a Gmsh 2 input written to ``.msh`` stays Gmsh 2 (meshio's 4.1 writer drops ``gmsh:physical``)."""
    if (
        output_format is None
        and data.file_format == "gmsh"
        and str(out).lower().endswith(".msh")
        and gmsh_major_version(path) == 2
    ):
        return "gmsh22"
    return output_format


def _write_repaired(data, path, out, result: RepairResult, output_format: str | None) -> StagedWrite | None:
    """Write the repaired mesh to a temporary file beside ``out`` (renamed by the caller's ``commit()``)."""
    constrained = result.mode == "constrained"
    carried = carry_cell_data(data.triangle_data, result.source_triangles)
    carried = gmsh_tags_for_new_triangles(carried, data.triangle_data, result.source_triangles)
    line_data = (
        data.line_data
        if not constrained
        else carry_cell_data(data.line_data, line_sources(data.lines, result.lines, result.vertex_map))
        if data.line_data
        else {}
    )
    return write_mesh(
        out,
        data.points,
        result.triangles,
        point_data=data.point_data,
        triangle_data=carried,
        file_format=_output_format(data, path, out, output_format),
        lines=result.lines if constrained else data.lines,
        commit=False,
        line_data=line_data,
    )


@dataclass
class RepairReport:
    """What :func:`repair_file` did: the file, the repair's statistics and the verdict on the output.

    Attributes
    ----------
    file : str
        The input, as named to :func:`repair_file`.
    points, input_triangles : int
        Of the input file.
    projection : str
        How the points were put in the plane (see :func:`delcheck.io.project_to_plane`).
    delaunay : bool
        The output is Delaunay (constrained Delaunay in ``"constrained"`` mode,
        where unused points outside the domain are allowed).
    findings : list of dict
        The input's non-error findings, as :meth:`delcheck.findings.Finding.to_dict`.
    output : str or None
        Where the result was written; None for a dry run.
    result : RepairResult
        The repair itself (arrays included); :meth:`to_dict` gives its statistics.
    """

    file: str
    points: int
    input_triangles: int
    projection: str
    delaunay: bool
    result: RepairResult
    output: str | None = None
    findings: list[dict[str, Any]] = field(default_factory=list)

    @property
    def dry_run(self) -> bool:
        """Nothing was written."""
        return self.output is None

    def to_dict(self) -> dict[str, Any]:
        """Plain JSON-able values (``delcheck repair --format json``)."""
        return {
            "file": self.file,
            "points": self.points,
            "input_triangles": self.input_triangles,
            "projection": self.projection,
            **self.result.to_dict(),
            "delaunay": self.delaunay,
            "findings": self.findings,
            "output": self.output,
            "dry_run": self.dry_run,
        }


def repair_file(
    path,
    out=None,
    *,
    mode: str = "delaunay",
    rebuild: bool = False,
    merge_duplicates: bool = False,
    input_format: str | None = None,
    output_format: str | None = None,
    name: str | None = None,
) -> RepairReport:
    """Read a mesh, :func:`delcheck.repair` it, and write the result (``delcheck repair``).

    Every vertex is written in its original order with its stored coordinates
    (z included) and point data. Output triangles that are input triangles
    keep their cell data; see :func:`carry_cell_data` for the others (Gmsh's
    ``gmsh:physical`` and ``gmsh:geometrical`` tags: the input's most common). Line
    cells are written back (in constrained mode, split where an inserted
    point fell on one) where the output format stores them.

    Parameters
    ----------
    path : str or os.PathLike
    out : str or os.PathLike, optional
        Where to write; nothing is written when None (a dry run). The file is
        written atomically, and only after the result passed the exact check;
        a file written by meshio is read back before it replaces ``out`` and
        must hold the repaired points and triangles (else InternalError, and
        nothing is written).
    mode, rebuild, merge_duplicates
        As for :func:`delcheck.repair`.
    input_format, output_format : str, optional
        meshio format names, instead of guessing from the extensions.
    name : str, optional
        The input's name in the report (default ``str(path)``), for a
        ``path`` that stands for something else, such as a copy of standard input.

    Returns
    -------
    RepairReport

    Raises
    ------
    ReadError, WriteError, InvalidMeshError, InternalError
    """
    data = read_mesh(path, file_format=input_format)
    projection = project_to_plane(data.points)

    # Written under a temporary name while the self-check runs, renamed over ``out`` once it
    # passed. A write that fails is reported only then, as if written after.
    staged: list[StagedWrite] = []
    failed: list[WriteError] = []

    def write_staged(result: RepairResult) -> None:
        try:
            handle = _write_repaired(data, path, out, result, output_format)
        except WriteError as exc:
            failed.append(exc)
            return
        if handle is not None:
            staged.append(handle)

    from ._repair.driver import repair_arrays

    try:
        result = repair_arrays(
            projection.xy,
            data.triangles,
            data.lines if mode == "constrained" else None,
            mode=mode,
            rebuild=rebuild,
            merge_duplicates=merge_duplicates,
            meanwhile=None if out is None else write_staged,
        )
        if failed:
            raise failed[0]
        if staged:
            staged[0].commit()
    finally:
        for handle in staged:
            handle.discard()
    checked = result.check
    assert checked is not None
    # repair_arrays raised InternalError had the result not passed; in constrained mode
    # unused points outside the domain are allowed (they cannot be inserted).
    delaunay = bool(
        checked.valid
        and not checked.non_delaunay_edges
        and not checked.missing_constraints
        and (mode == "constrained" or checked.delaunay)
    )
    return RepairReport(
        file=str(path) if name is None else name,
        points=int(len(data.points)),
        input_triangles=int(len(data.triangles)),
        projection=projection.kind,
        delaunay=delaunay,
        result=result,
        output=None if out is None else str(out),
        findings=[f.to_dict() for f in result.findings],
    )
