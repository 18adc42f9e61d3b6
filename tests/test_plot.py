"""delcheck.plot: files written atomically in each format, zoom, panels, errors."""

from __future__ import annotations

import builtins
import os

import meshgen
import numpy as np
import pytest

from delcheck.errors import InvalidMeshError, UsageError, WriteError

HEADERS = {"png": b"\x89PNG\r\n\x1a\n", "pdf": b"%PDF-"}


@pytest.fixture
def mesh():
    pts, tris = meshgen.random_delaunay(60, 3)
    return pts, meshgen.perturbed(pts, tris, 8, 3)


def _report(mesh):
    from delcheck.check import verify

    return verify(*mesh)


@pytest.mark.parametrize("fmt", ["png", "svg", "pdf"])
def test_each_format_has_its_header(tmp_path, mesh, fmt):
    pytest.importorskip("matplotlib")
    from delcheck.plot import plot

    out = plot(*mesh, tmp_path / f"m.{fmt}", bad_edges=_report(mesh), star_vertex=4, title="t")
    data = out.read_bytes()
    assert out == tmp_path / f"m.{fmt}" and len(data) > 1000
    if fmt == "svg":
        assert b"<svg" in data[:1000]
    else:
        assert data.startswith(HEADERS[fmt])
    # Atomic: no temporary file is left next to the picture.
    assert sorted(p.name for p in tmp_path.iterdir()) == [f"m.{fmt}"]
    assert (out.stat().st_mode & 0o777) == 0o644


def test_uppercase_extension_and_str_path(tmp_path, mesh):
    pytest.importorskip("matplotlib")
    from delcheck.plot import plot

    out = plot(*mesh, str(tmp_path / "M.PNG"))
    assert out.read_bytes().startswith(HEADERS["png"])


def test_overwrite_keeps_mode(tmp_path, mesh):
    pytest.importorskip("matplotlib")
    from delcheck.plot import plot

    target = tmp_path / "m.png"
    target.write_bytes(b"old")
    os.chmod(target, 0o600)
    plot(*mesh, target)
    assert target.read_bytes().startswith(HEADERS["png"]) and (target.stat().st_mode & 0o777) == 0o600


def test_zoom_changes_axes_limits(mesh):
    pytest.importorskip("matplotlib")
    from delcheck.plot import figure

    pts, tris = mesh
    bad = [[0, 1]] if [0, 1] in np.sort(tris[:, :2], axis=1).tolist() else [sorted(tris[0, :2].tolist())]
    full = figure(pts, tris, bad_edges=bad).axes[0]
    zoomed = figure(pts, tris, bad_edges=bad, zoom=True).axes[0]
    fx, zx = full.get_xlim(), zoomed.get_xlim()
    fy, zy = full.get_ylim(), zoomed.get_ylim()
    assert (zx[1] - zx[0]) < (fx[1] - fx[0]) and (zy[1] - zy[0]) < (fy[1] - fy[0])
    # The offending edge is inside the zoomed view.
    for v in bad[0]:
        assert zx[0] <= pts[v, 0] <= zx[1] and zy[0] <= pts[v, 1] <= zy[1]
    # Zoom never shows more than the full view.
    assert zx[0] >= fx[0] and zx[1] <= fx[1] and zy[0] >= fy[0] and zy[1] <= fy[1]


def test_zoom_to_star_without_bad_edges(mesh):
    pytest.importorskip("matplotlib")
    from delcheck.plot import figure

    pts, tris = mesh
    full = figure(pts, tris, star_vertex=10).axes[0].get_xlim()
    zoomed = figure(pts, tris, star_vertex=10, zoom=True).axes[0].get_xlim()
    assert zoomed[1] - zoomed[0] < full[1] - full[0]
    # Nothing to zoom to: the full view.
    assert figure(pts, tris, zoom=True).axes[0].get_xlim() == full


def test_repaired_gives_two_panels(tmp_path, mesh):
    pytest.importorskip("matplotlib")
    from delcheck.plot import figure, plot

    pts, tris = mesh
    good = meshgen.scipy_delaunay(pts)
    fig = figure(pts, tris, bad_edges=_report(mesh), repaired_triangles=good)
    assert len(fig.axes) == 2
    assert [ax.get_title() for ax in fig.axes] == ["input", "repaired (Delaunay)"]
    assert fig.axes[0].get_xlim() == fig.axes[1].get_xlim()
    assert plot(pts, tris, tmp_path / "r.png", repaired_triangles=good).stat().st_size > 1000


def test_accepts_report_rows_pairs_and_3d_points(tmp_path, mesh):
    pytest.importorskip("matplotlib")
    from delcheck.plot import figure

    pts, tris = mesh
    report = _report(mesh)
    pairs = [row["edge"] for row in report.non_delaunay_edges]
    for bad in (report, report.non_delaunay_edges, pairs, np.array(pairs), None, []):
        figure(pts, tris, bad_edges=bad)
    pts3 = np.column_stack([pts, np.ones(len(pts))])
    assert len(figure(pts3, tris).axes) == 1


def test_big_mesh_is_rasterized_and_small(tmp_path):
    pytest.importorskip("matplotlib")
    from delcheck.plot import figure, plot

    pts, tris = meshgen.random_delaunay(6000, 1)
    fig = figure(pts, tris)
    grey = [c for c in fig.axes[0].collections if c.get_rasterized()]
    assert grey and max(grey[0].get_linewidths()) < 0.3
    out = plot(pts, tris, tmp_path / "big.svg")
    assert out.stat().st_size < 4_000_000


def test_usage_errors(tmp_path, mesh):
    pytest.importorskip("matplotlib")
    from delcheck.plot import plot

    pts, tris = mesh
    with pytest.raises(UsageError, match="png"):
        plot(pts, tris, tmp_path / "m.jpg")
    with pytest.raises(UsageError):
        plot(pts, tris, tmp_path / "m.png", star_vertex=len(pts))
    with pytest.raises(UsageError):
        plot(pts, tris, tmp_path / "m.png", bad_edges=[[0, len(pts)]])
    with pytest.raises(InvalidMeshError):
        plot(pts, np.array([[0, 1, len(pts)]]), tmp_path / "m.png")
    with pytest.raises(WriteError):
        plot(pts, tris, tmp_path / "missing" / "m.png")
    assert list(tmp_path.iterdir()) == []


def test_missing_matplotlib_is_a_usage_error(monkeypatch, tmp_path, mesh):
    real_import = builtins.__import__

    def no_matplotlib(name, *args, **kwargs):
        if name == "matplotlib" or name.startswith("matplotlib."):
            raise ImportError(f"No module named {name!r}")
        return real_import(name, *args, **kwargs)

    monkeypatch.setattr(builtins, "__import__", no_matplotlib)
    import importlib.util

    real_find_spec = importlib.util.find_spec
    monkeypatch.setattr(
        importlib.util,
        "find_spec",
        lambda name, *a: None if name.split(".")[0] == "matplotlib" else real_find_spec(name, *a),
    )
    from delcheck.plot import plot

    with pytest.raises(UsageError, match=r"pip install 'delcheck\[plot\]'"):
        plot(*mesh, tmp_path / "m.png")
    # plot_file says so before reading anything (the file does not even exist).
    from delcheck.plot import plot_file

    with pytest.raises(UsageError, match="matplotlib is not installed"):
        plot_file(tmp_path / "missing.obj", tmp_path / "m.png")
    assert list(tmp_path.iterdir()) == []


def test_importing_the_module_does_not_import_matplotlib():
    import subprocess
    import sys

    code = "import sys, delcheck.plot; print('matplotlib' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"


def test_plot_file(tmp_path, mesh):
    pytest.importorskip("matplotlib")
    from delcheck.plot import plot_file

    path = meshgen.write(tmp_path, *mesh, "obj")
    out, report = plot_file(path, tmp_path / "m.png", star_vertex=3, zoom=True)
    assert out.read_bytes().startswith(HEADERS["png"]) and not report.delaunay and report.non_delaunay_edges
    out, paper = plot_file(path, tmp_path / "p.svg", method="paper")
    assert paper.findings[-1].code == "method_paper" and b"<svg" in out.read_bytes()[:1000]
    with pytest.raises(UsageError):
        plot_file(path, tmp_path / "m.png", method="fast")
    with pytest.raises(UsageError):
        plot_file(path, tmp_path / "m.gif")


def test_plot_file_repaired(tmp_path, mesh):
    pytest.importorskip("matplotlib")
    from delcheck.plot import plot_file

    path = meshgen.write(tmp_path, *mesh, "obj")
    out, _ = plot_file(path, tmp_path / "r.pdf", repaired=True)
    assert out.read_bytes().startswith(HEADERS["pdf"])


def test_plot_file_invalid_mesh_is_drawn(tmp_path):
    pytest.importorskip("matplotlib")
    from delcheck.plot import plot_file

    pts = np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [1.0, 1.0]])
    tris = np.array([[0, 1, 2], [0, 1, 3]])  # folded: both triangles on one side of (0, 1)
    path = meshgen.write(tmp_path, pts, tris, "obj")
    out, report = plot_file(path, tmp_path / "bad.png")
    assert not report.valid and report.exit_code == 3 and out.stat().st_size > 1000


@pytest.mark.parametrize("where", [0.0, 1.0, 1e20, -3e200, 5e-324, -1.7e308])
def test_zoom_on_points_that_all_coincide(where):
    # An invalid mesh whose points are one point (at 5e-324 a centred mesh rounds to this): the zoom
    # found a zero margin, and the unit margin of the full view vanished next to 1e20; matplotlib
    # warned about singular limits. Now the full view is kept, with a margin relative to the point.
    pytest.importorskip("matplotlib")
    import warnings

    from delcheck.plot import figure

    pts = np.full((4, 2), where)
    tris = np.array([[0, 1, 2], [0, 2, 3]])
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        for kw in ({"star_vertex": 0}, {"bad_edges": [[0, 2]]}):
            ax = figure(pts, tris, zoom=True, **kw).axes[0]
            (x0, x1), (y0, y1) = ax.get_xlim(), ax.get_ylim()
            assert x0 < x1 and y0 < y1
