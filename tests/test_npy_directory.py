"""A directory of points.npy, triangles.npy (and lines.npy) read in memory: delcheck.formats.npy.

The in-memory verify of such a directory equals :func:`delcheck.check.verify`
of the arrays written into it (itself tested against the Fraction oracle,
which one case asserts directly), the command line's JSON equals that of the
distributed verify (``--workers 1``) of the same directory, and every broken
directory is one line on stderr naming it, exit 2, nothing on stdout.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys

import meshgen
import numpy as np
import oracle
import pytest
from click.testing import CliRunner

from delcheck.check import verify
from delcheck.cli import main
from delcheck.errors import ReadError
from delcheck.files import verify_file
from delcheck.io import read_mesh, write_mesh


def run(*args):
    result = CliRunner().invoke(main, list(map(str, args)), catch_exceptions=False)
    return result.exit_code, result.stdout, result.stderr


def save(directory, points, triangles, lines=None):
    directory.mkdir()
    np.save(directory / "points.npy", points)
    np.save(directory / "triangles.npy", triangles)
    if lines is not None:
        np.save(directory / "lines.npy", lines)
    return directory


def without_seconds(d: dict) -> dict:
    d = dict(d)
    d.pop("seconds")
    return d


def _flipped(n: int, seed: int):
    pts, tris = meshgen.random_delaunay(n, seed)
    flipped = meshgen.perturbed(pts, tris, 6, seed)
    return pts, flipped


@pytest.mark.parametrize(
    ("case", "projection"),
    [("valid", "2d"), ("non_delaunay", "2d"), ("planar", "planar"), ("height_field", "height_field")],
)
def test_verify_of_a_directory_equals_verify_of_its_arrays(tmp_path, case, projection):
    pts, tris = meshgen.random_delaunay(80, 3) if case == "valid" else _flipped(80, 3)
    stored = pts
    if case == "planar":
        stored = np.c_[pts, np.full(len(pts), 2.5)]
    elif case == "height_field":
        stored = np.c_[pts, np.sin(7 * pts[:, 0])]
    d = save(tmp_path / case, stored, tris.astype(np.int32))
    got = verify_file(d).to_dict()
    expected = verify(pts, tris, projection=projection, file=str(d)).to_dict()
    assert without_seconds(got) == without_seconds(expected)
    assert got["delaunay"] is (case == "valid")


def test_the_non_delaunay_edges_are_the_oracles(tmp_path):
    pts, flipped = _flipped(60, 5)
    report = verify_file(save(tmp_path / "m", pts, flipped))
    rows = [(tuple(r["edge"]), tuple(r["opposite"])) for r in report.non_delaunay_edges]
    assert rows == oracle.non_delaunay_edges(pts, flipped) and rows


def test_lines_are_line_cells_and_constrained_verify_fixes_them(tmp_path):
    pts, tris, segs = meshgen.square_with_segments(1)
    flipped = meshgen.perturbed(pts, tris, 4, 1, fixed=segs)
    d = save(tmp_path / "cdt", pts, flipped, np.asarray(segs, dtype=np.uint16))
    assert read_mesh(d).lines.tolist() == np.asarray(segs).tolist()
    for mode in ("constrained", "delaunay"):
        got = verify_file(d, mode=mode).to_dict()
        expected = verify(pts, flipped, segs, mode=mode, projection="2d", file=str(d)).to_dict()
        assert without_seconds(got) == without_seconds(expected)
    constrained = verify_file(d, mode="constrained")
    rows = [(tuple(r["edge"]), tuple(r["opposite"])) for r in constrained.non_delaunay_edges]
    assert rows == oracle.non_delaunay_edges(pts, flipped, fixed=segs) and rows
    code, stdout, _ = run("verify", "--constrained", "--format", "json", d)
    assert code == 1 and json.loads(stdout)["constrained_edges"] == constrained.constrained_edges > 0


def test_fortran_order_and_other_types_read_the_same(tmp_path):
    pts, flipped = _flipped(40, 2)
    c_order = read_mesh(save(tmp_path / "c", pts, flipped))
    other = read_mesh(
        save(tmp_path / "f", np.asfortranarray(pts.astype(">f8")), np.asfortranarray(flipped.astype(">u4")))
    )
    for mesh in (c_order, other):
        assert mesh.points.dtype == np.float64 and mesh.triangles.dtype == np.int64
        assert mesh.points.flags.c_contiguous and mesh.triangles.flags.c_contiguous
        assert mesh.file_format == "npy" and mesh.lines.shape == (0, 2)
    assert c_order.points.tobytes() == other.points.tobytes() == pts.tobytes()
    assert c_order.triangles.tolist() == other.triangles.tolist() == flipped.tolist()


def test_cli_json_equals_the_distributed_verify(tmp_path):
    pytest.importorskip("distributed")
    pts, flipped = _flipped(300, 7)
    d = save(tmp_path / "m", pts, flipped)
    outputs = []
    for extra in ([], ["--workers", "1"]):
        done = subprocess.run(
            [sys.executable, "-m", "delcheck", "verify", *extra, "--format", "json", str(d)],
            capture_output=True,
            text=True,
            timeout=120,
        )
        assert done.returncode == 1, done.stderr
        outputs.append(without_seconds(json.loads(done.stdout)))
    assert outputs[0] == outputs[1]
    assert outputs[0]["non_delaunay_edges"]


def test_star_plot_and_repair_read_a_directory(tmp_path):
    pts, flipped = _flipped(50, 4)
    d = save(tmp_path / "m", pts, flipped)
    ply = tmp_path / "m.ply"
    write_mesh(ply, pts, flipped)
    star_dir, star_ply = (json.loads(run("star", "--format", "json", p, 7)[1]) for p in (d, ply))
    assert star_dir.pop("file") == str(d) and star_ply.pop("file") == str(ply)
    assert star_dir == star_ply
    out = tmp_path / "out.ply"
    code, _, stderr = run("repair", d, out)
    assert code == 0, stderr
    repaired = read_mesh(out)
    assert repaired.points[:, :2].tobytes() == pts.tobytes()
    assert oracle.is_delaunay(pts, repaired.triangles.tolist())
    pytest.importorskip("matplotlib")
    code, _, stderr = run("plot", d, tmp_path / "m.png")
    assert code == 0, stderr
    assert (tmp_path / "m.png").stat().st_size > 0


def test_writing_a_directory_is_refused(tmp_path):
    pts, flipped = _flipped(30, 1)
    d = save(tmp_path / "m", pts, flipped)
    before = {name: (d / name).read_bytes() for name in os.listdir(d)}
    code, stdout, stderr = run("repair", "--in-place", d)
    assert code == 2 and stdout == "" and "directory of .npy arrays" in stderr
    code, stdout, stderr = run("repair", "--mesh-format", "npy", d, tmp_path / "out")
    assert code == 2 and stdout == "" and "does not write directories of .npy arrays" in stderr
    assert {name: (d / name).read_bytes() for name in os.listdir(d)} == before
    assert sorted(os.listdir(tmp_path)) == ["m"]


class _MakeDirectory:
    """Pickled, it would make a directory when loaded: the reader must never unpickle."""

    def __init__(self, path):
        self.path = str(path)

    def __reduce__(self):
        return (os.mkdir, (self.path,))


def _points_of_objects(d, tmp_path):
    np.save(d / "points.npy", np.array([[_MakeDirectory(tmp_path / "unpickled"), 0.0]] * 3, dtype=object))


def _points_with_four_columns(d, tmp_path):
    np.save(d / "points.npy", np.zeros((3, 4)))


def _truncated_triangles(d, tmp_path):
    data = (d / "triangles.npy").read_bytes()
    (d / "triangles.npy").write_bytes(data[:-4])


def _no_triangles(d, tmp_path):
    (d / "triangles.npy").unlink()


def _lines_of_floats(d, tmp_path):
    np.save(d / "lines.npy", np.array([[0.0, 1.0]]))


def _no_points(d, tmp_path):
    np.save(d / "points.npy", np.zeros((0, 2)))


def _not_npy(d, tmp_path):
    (d / "triangles.npy").write_bytes(b"0 1 2\n")


@pytest.mark.parametrize(
    ("spoil", "message"),
    [
        (_points_of_objects, "points.npy: not a 2-D array of numbers"),
        (_points_with_four_columns, r"points.npy: points must be numbers of shape \(n, 2\) or \(n, 3\), not \(3, 4\)"),
        (_truncated_triangles, "triangles.npy: the header declares more rows than the file holds"),
        (_no_triangles, "no triangles.npy"),
        (_lines_of_floats, r"lines.npy: lines must be integers of shape \(k, 2\), not \(1, 2\) float64"),
        (_not_npy, "triangles.npy: not a .npy file"),
        (_no_points, "points.npy: no points"),
    ],
)
def test_a_broken_directory_is_one_line_and_exit_2(tmp_path, spoil, message):
    pts, tris = meshgen.random_delaunay(20, 1)
    d = save(tmp_path / "bad", pts, tris)
    spoil(d, tmp_path)
    with pytest.raises(ReadError, match=message):
        read_mesh(d)
    for command in (["verify"], ["verify", "--constrained"], ["star", "--format", "json"]):
        args = [*command, d] + ([0] if command[0] == "star" else [])
        code, stdout, stderr = run(*args)
        assert code == 2 and stdout == "", (command, stdout)
        assert stderr.count("\n") == 1 and stderr.startswith(f"delcheck: {d}: ") and "Traceback" not in stderr
    assert not (tmp_path / "unpickled").exists()


def test_a_directory_without_points_npy_is_still_no_mesh(tmp_path):
    (tmp_path / "empty").mkdir()
    with pytest.raises(ReadError, match="is a directory, not a mesh file"):
        read_mesh(tmp_path / "empty")
    np.save(tmp_path / "points.npy", np.zeros((3, 2)))
    with pytest.raises(ReadError, match="the npy format is a directory"):
        read_mesh(tmp_path / "points.npy", file_format="npy")
    result = CliRunner().invoke(main, ["verify", "--input-format", "npy", "-"], input=b"\x93NUMPY")
    assert result.exit_code == 2 and result.stdout == ""
    assert "cannot come on one stream" in result.stderr and result.stderr.count("\n") == 1
