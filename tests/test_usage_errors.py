"""One exception for a wrong call at the library edge: delcheck.errors.UsageError, exit 2.

A badly shaped ``points`` or ``triangles`` array, or a bad option value, raises
it from every public function, never a bare numpy error (which the command
line would report as exit 4, an internal error). It is a ``ValueError`` too.
"""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest

import delcheck
from delcheck import adapters, io, meshdata, quality, validity
from delcheck.errors import EXIT_USAGE, InvalidMeshError, UsageError

SQUARE = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])
TRIS = np.array([[0, 1, 2], [0, 2, 3]])

BAD_POINTS = {
    "3 columns": np.zeros((4, 3)),  # the array functions take the plane's points
    "1 column": np.zeros((4, 1)),
    "3-D array": np.zeros((2, 2, 2)),
    "text": np.array([["a", "b"]] * 4),
    "ragged rows": [[0.0, 0.0], [1.0], [1.0, 1.0], [0.0, 1.0]],
}
BAD_TRIANGLES = {
    "4 columns, 12 ids": np.array([[0, 1, 2, 3]] * 3),  # reshaping would silently make 4 triangles of them
    "2 columns": np.array([[0, 1], [2, 3]]),
    "flat, not a multiple of 3": np.array([0, 1, 2, 3]),
    "floats": TRIS.astype(float),
    "3-D array": TRIS.reshape(1, 2, 3),
}


def _calls_with_points():
    return {
        "verify": lambda p: delcheck.verify(p, TRIS),
        "star": lambda p: delcheck.star(p, TRIS, vertex=0),
        "validate": lambda p: validity.validate(p, TRIS),
        "is_valid": lambda p: validity.is_valid(p, TRIS),
        "assert_delaunay": lambda p: delcheck.testing.assert_delaunay(p, TRIS),
    }


def _calls_with_triangles():
    return {
        "verify": lambda t: delcheck.verify(SQUARE, t),
        "star": lambda t: delcheck.star(SQUARE, t, vertex=0),
        "validate": lambda t: validity.validate(SQUARE, t),
        "as_triangulation": lambda t: delcheck.verify((SQUARE, t)),
        "assert_valid_triangulation": lambda t: delcheck.testing.assert_valid_triangulation(SQUARE, t),
    }


@pytest.mark.parametrize("call", sorted(_calls_with_points()))
@pytest.mark.parametrize("shape", sorted(BAD_POINTS))
def test_badly_shaped_points_are_a_usage_error(call, shape):
    with pytest.raises(UsageError, match="points"):
        _calls_with_points()[call](BAD_POINTS[shape])


@pytest.mark.parametrize("call", sorted(_calls_with_triangles()))
@pytest.mark.parametrize("shape", sorted(BAD_TRIANGLES))
def test_badly_shaped_triangles_are_a_usage_error(call, shape):
    with pytest.raises(UsageError, match="triangles"):
        _calls_with_triangles()[call](BAD_TRIANGLES[shape])


@pytest.mark.parametrize("shape", ["3-D array", "1 column", "text"])
def test_files_and_projection_refuse_bad_points(tmp_path, shape):
    with pytest.raises(UsageError, match="points"):
        meshdata.project_to_plane(BAD_POINTS[shape])
    with pytest.raises(UsageError, match="points"):
        io.write_mesh(tmp_path / "m.ply", BAD_POINTS[shape], TRIS)
    assert list(tmp_path.iterdir()) == []  # nothing written


def test_write_mesh_refuses_bad_triangles(tmp_path):
    for bad in (np.array([[0, 1], [2, 3]]), TRIS.astype(float)):
        with pytest.raises(UsageError, match="triangles"):
            io.write_mesh(tmp_path / "m.ply", SQUARE, bad)
    assert list(tmp_path.iterdir()) == []


def test_plot_figure_refuses_bad_shapes():
    pytest.importorskip("matplotlib")
    from delcheck.plot import figure

    with pytest.raises(UsageError, match="points"):
        figure(np.zeros((4, 1)), TRIS)
    with pytest.raises(UsageError, match="triangles"):
        figure(SQUARE, np.array([[0, 1], [2, 3]]))


def test_adapters_refuse_odd_flat_coordinates():
    with pytest.raises(UsageError, match="odd length"):
        adapters.as_triangulation(np.zeros(7), [0, 1, 2])


@pytest.mark.parametrize(
    "call",
    [
        lambda: delcheck.verify(SQUARE, TRIS, mode="strict"),
        lambda: delcheck.verify(SQUARE, TRIS, tolerance_deg=-1.0),
        lambda: delcheck.verify(SQUARE, TRIS, lines=[[0, 1, 2]], mode="constrained"),
        lambda: delcheck.star(SQUARE, TRIS, vertex=4),
        lambda: delcheck.star(SQUARE, TRIS, vertex=-1),
        lambda: quality.min_angle_threshold(70.0),
        lambda: quality.radius_edge_threshold(0.5),
    ],
)
def test_bad_values_are_usage_errors_and_value_errors(call):
    with pytest.raises(UsageError) as caught:
        call()
    assert isinstance(caught.value, ValueError) and caught.value.exit_code == EXIT_USAGE == 2


def test_well_shaped_arrays_still_pass():
    """The shape checks refuse only the wrong shapes: flat Delaunator arrays and (m, 3) ids of any int type pass."""
    assert delcheck.verify(SQUARE.reshape(-1), TRIS.reshape(-1).astype(np.uint32)).delaunay
    assert delcheck.verify(SQUARE.astype(np.int64), TRIS.astype(np.int32)).cocircular_edges == 1
    assert delcheck.star(SQUARE, TRIS, vertex=0).to_dict()["link"] == [1, 2, 3]


def test_star_of_an_invalid_mesh_is_an_invalid_mesh_error():
    collinear = np.array([[0.0, 0.0], [1.0, 0.0], [2.0, 0.0]])
    with pytest.raises(InvalidMeshError, match="zero_area"):
        delcheck.star(collinear, [[0, 1, 2]], vertex=0)


def test_the_cli_maps_a_library_usage_error_to_exit_2_and_one_line(capsys):
    from delcheck.cli import _run

    result, code, message = _run("mesh.obj", False, lambda: delcheck.verify(np.zeros((4, 3)), TRIS))
    out, err = capsys.readouterr()
    assert (result, code, out) == (None, EXIT_USAGE, "")
    assert err.count("\n") == 1 and err.startswith("delcheck: mesh.obj: points must have shape (n, 2)")


def test_the_command_maps_a_usage_error_to_exit_2(tmp_path):
    pytest.importorskip("matplotlib")
    mesh = tmp_path / "square.obj"
    mesh.write_text("v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3\nf 1 3 4\n")
    done = subprocess.run(
        [sys.executable, "-m", "delcheck", "plot", str(mesh), str(tmp_path / "out.bmp")],
        capture_output=True,
        text=True,
    )
    assert done.returncode == EXIT_USAGE and done.stdout == ""
    assert done.stderr.count("\n") == 1 and "cannot tell the picture format" in done.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == ["square.obj"]
