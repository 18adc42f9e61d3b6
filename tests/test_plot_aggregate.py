"""delcheck.plot_aggregate and the big-mesh pictures: counts per cell, clusters, windows, one edge."""

from __future__ import annotations

import meshgen
import numpy as np
import oracle
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from delcheck.errors import UsageError
from delcheck.plot_aggregate import cell_counts, circumcircle, edge_detail, grid_shape, in_view, worst_clusters


@settings(max_examples=40, deadline=None)
@given(st.integers(1, 300), st.integers(1, 9), st.integers(1, 9), st.integers(0, 2**32 - 1))
def test_cell_counts_match_numpy_histogram(k, rows, cols, seed):
    rng = np.random.default_rng(seed)
    xy = rng.uniform(-0.5, 2.5, (k, 2))
    bounds = (0.0, 0.0, 2.0, 1.5)
    got = cell_counts(xy, bounds, (rows, cols))
    # numpy's histogram2d counts the right and top edges in the last bin, as cell_counts does.
    ref, _, _ = np.histogram2d(xy[:, 1], xy[:, 0], bins=(rows, cols), range=((0.0, 1.5), (0.0, 2.0)))
    assert got.shape == (rows, cols) and (got == ref).all()


def test_cell_counts_skip_non_finite_points():
    xy = np.array([[np.nan, 0.5], [0.5, np.inf], [0.5, 0.5]])
    assert cell_counts(xy, (0, 0, 1, 1), (1, 1)).tolist() == [[1]]


def test_grid_shape_keeps_cells_square():
    rows, cols = grid_shape((0, 0, 3, 1), 300)
    assert (rows, cols) == (100, 300)
    rows, cols = grid_shape((0, 0, 1, 4), 200)
    assert (rows, cols) == (200, 50)


@settings(max_examples=30, deadline=None)
@given(st.integers(0, 2**32 - 1))
def test_in_view_matches_brute_force(seed):
    rng = np.random.default_rng(seed)
    pts = rng.uniform(0, 10, (30, 2))
    rows = rng.integers(0, 30, (40, 3))
    x0, x1 = np.sort(rng.uniform(0, 10, 2))
    y0, y1 = np.sort(rng.uniform(0, 10, 2))
    got = in_view(pts, rows, (x0, y0, x1, y1))
    for r, keep in zip(rows, got):
        p = pts[r]
        boxes_meet = p[:, 0].max() >= x0 and p[:, 0].min() <= x1 and p[:, 1].max() >= y0 and p[:, 1].min() <= y1
        assert keep == boxes_meet


@settings(max_examples=30, deadline=None)
@given(st.integers(0, 2**32 - 1), st.integers(1, 4))
def test_worst_clusters_are_the_densest_blocks(seed, block):
    rng = np.random.default_rng(seed)
    counts = rng.poisson(0.7, (12, 10))
    clusters = worst_clusters(counts, (0.0, 0.0, 10.0, 12.0), k=3, block=block)
    # Brute force: the block sums, and the best one.
    sums = {}
    for r in range(0, 12, block):
        for c in range(0, 10, block):
            sums[(r // block, c // block)] = int(counts[r : r + block, c : c + block].sum())
    best = max(sums.values())
    if best == 0:
        assert clusters == []
        return
    assert clusters[0].count == best
    assert [c.count for c in clusters] == sorted((c.count for c in clusters), reverse=True)
    for c in clusters:
        x0, y0, x1, y1 = c.bounds
        assert x0 <= c.x <= x1 and y0 <= c.y <= y1 and c.count > 0
        # Its count is the count of its block.
        assert c.count == sums[(int(round(y0)) // block, int(round(x0)) // block)]
    # No two clusters touch: their blocks are at least one block apart.
    for a in clusters:
        for b in clusters:
            if a is not b:
                gap = max(abs(a.bounds[0] - b.bounds[0]), abs(a.bounds[1] - b.bounds[1]))
                assert gap >= 2 * block - 1e-9


def test_circumcircle_passes_through_its_points():
    rng = np.random.default_rng(3)
    for a, b, c in rng.uniform(-5, 5, (20, 3, 2)):
        x, y, r = circumcircle(a, b, c)
        for p in (a, b, c):
            assert np.hypot(p[0] - x, p[1] - y) == pytest.approx(r, rel=1e-9)
    assert circumcircle((0, 0), (1, 1), (2, 2))[2] == float("inf")


def test_edge_detail_agrees_with_the_oracle():
    from delcheck.mesh import Mesh

    pts, tris = meshgen.random_delaunay(40, 5)
    tris = meshgen.perturbed(pts, tris, 6, 5)
    mesh = Mesh.from_triangles(pts, meshgen.ccw(pts, tris))
    bad = {e: kl for e, kl in oracle.non_delaunay_edges(pts, tris)}
    assert bad
    for i, j in oracle.interior_edges(tris)[:25] + list(bad):
        d = edge_detail(mesh, tris, j, i)
        assert d.edge == (i, j) and not d.boundary
        assert d.delaunay == ((i, j) not in bad)
        assert sorted(d.opposite) == sorted(v for t in d.triangles for v in tris[t] if v not in (i, j))
        assert all({i, j} <= set(tris[t].tolist()) for t in d.triangles) and len(d.triangles) == 2
        x, y, r = d.circle
        for v in (i, j, d.opposite[0]):
            assert np.hypot(*(pts[v] - (x, y))) == pytest.approx(r, rel=1e-9)
        inside = np.hypot(*(pts[d.opposite[1]] - (x, y))) < r
        assert inside == (not d.delaunay) and (d.angle_excess_deg > 0) == (not d.delaunay)
    i, j = oracle.boundary_edges(tris)[0]
    d = edge_detail(mesh, tris, i, j)
    assert d.boundary and d.delaunay and len(d.triangles) == 1 and d.angle_excess_deg is None
    with pytest.raises(UsageError, match="not an edge"):
        edge_detail(mesh, tris, 0, 0)
    with pytest.raises(UsageError, match="vertex id"):
        edge_detail(mesh, tris, 0, len(pts))


def _meshes():
    pts, tris = meshgen.random_delaunay(50, 4)
    yield "delaunay", pts, tris, False
    yield "flipped", pts, meshgen.perturbed(pts, tris, 8, 4), False
    yield "clockwise", pts, meshgen.perturbed(pts, tris, 3, 5)[:, ::-1], False
    yield "unused point", pts, tris[~(tris == 7).any(axis=1)], False
    yield "folded", np.array([[0.0, 0], [1, 0], [0, 1], [1, 1]]), np.array([[0, 1, 2], [0, 1, 3]]), False
    dup = np.vstack([pts, pts[:3]])
    yield "duplicates", dup, tris, False
    yield "duplicates merged", dup, np.where(tris < 3, tris + len(pts), tris), True
    grid_pts, grid_tris = meshgen.grid(6, 5)
    yield "cocircular grid", grid_pts, grid_tris, False


@pytest.mark.parametrize("name, pts, tris, merge", list(_meshes()), ids=[m[0] for m in _meshes()])
def test_picture_check_is_verify_without_rows(name, pts, tris, merge):
    from delcheck.check import verify
    from delcheck.plot_aggregate import picture_check

    full = verify(pts, tris, merge_duplicates=merge, projection="height_field")
    quick = picture_check(pts, tris, merge_duplicates=merge, projection="height_field")
    assert quick.non_delaunay_edges.tolist() == [r["edge"] for r in full.non_delaunay_edges]
    a, b = full.to_dict(), quick.report.to_dict()
    for d in (a, b):
        del d["non_delaunay_edges"], d["seconds"]
    assert a == b
    assert (quick.valid, quick.delaunay) == (full.valid, full.delaunay)


# ------------------------------------------------------------------ the pictures


@pytest.fixture(scope="module")
def big_mesh():
    pts, tris = meshgen.random_delaunay(3000, 11)
    return pts, tris


def test_a_dense_view_is_aggregated_with_a_colour_bar_and_clusters(big_mesh, monkeypatch):
    pytest.importorskip("matplotlib")
    import delcheck.plot_aggregate
    from delcheck.plot import figure

    # 9k edges on a 900 x 900 pixel view: dense once the rule allows fewer than 0.01 edges per pixel.
    assert figure(*big_mesh).axes[0].collections
    monkeypatch.setattr(delcheck.plot_aggregate, "AGGREGATE_ABOVE", 0.01)

    pts, tris = big_mesh
    # Red edges in one corner only: the densest cluster must be there.
    corner = np.flatnonzero((pts[tris].max(axis=1) < 0.2).all(axis=1))
    bad = np.sort(tris[corner][:, :2], axis=1)
    fig = figure(pts, tris, bad_edges=bad)
    ax = fig.axes[0]
    assert len(fig.axes) == 2  # the panel and its colour bar
    assert not [c for c in ax.collections if c.__class__.__name__ == "LineCollection"]
    assert len(ax.images) == 2  # vertices per cell, edges per cell
    listing = [t.get_text() for t in ax.texts if t.get_text().startswith("densest")][0]
    first = listing.splitlines()[1]  # "1: N at (x, y)"
    x, y = (float(v) for v in first.split("(")[1].rstrip(")").split(","))
    assert x < 0.2 and y < 0.2
    assert "colorbar" in fig.axes[1].get_label() or fig.axes[1].get_ylabel().startswith("non-Delaunay")
    # The same mesh drawn as edges when asked.
    assert [c for c in figure(pts, tris, bad_edges=bad, aggregate=False).axes[0].collections]


def test_a_window_draws_only_what_it_shows_in_full_detail(big_mesh):
    pytest.importorskip("matplotlib")
    from delcheck.plot import figure

    pts, tris = big_mesh
    ax = figure(pts, tris, window=(0.4, 0.4, 0.6, 0.6)).axes[0]
    assert ax.get_xlim() == (0.4, 0.6) and ax.get_ylim() == (0.4, 0.6)
    grey = ax.collections[0]
    segments = grey.get_segments()
    ref = {
        tuple(e)
        for e in oracle.interior_edges(tris) + oracle.boundary_edges(tris)
        if (np.abs(pts[list(e)] - 0.5) <= 0.1).all()
    }  # edges wholly inside the window
    drawn = {tuple(sorted(map(tuple, s))) for s in segments}
    assert {tuple(sorted(map(tuple, pts[list(e)]))) for e in ref} <= drawn
    assert len(segments) < len(tris) / 4  # not the whole mesh
    with pytest.raises(UsageError):
        figure(pts, tris, window=(1, 0, 0, 1))


def test_edge_view_shows_its_triangles_circle_and_excess(tmp_path):
    pytest.importorskip("matplotlib")
    from delcheck.check import verify
    from delcheck.plot import figure, plot

    pts, tris = meshgen.random_delaunay(80, 2)
    tris = meshgen.perturbed(pts, tris, 5, 2)
    row = verify(pts, tris).non_delaunay_edges[0]
    i, j = row["edge"]
    ax = figure(pts, tris, edge=(i, j)).axes[0]
    text = "\n".join(t.get_text() for t in ax.texts)
    assert f"edge ({i}, {j})" in text and "not Delaunay" in text and f"{row['angle_excess_deg']:.4g}°" in text
    for v in row["edge"] + row["opposite"]:
        assert str(v) in [t.get_text() for t in ax.texts]
        x0, x1 = ax.get_xlim()
        assert x0 <= pts[v, 0] <= x1
    assert [p for p in ax.patches if p.__class__.__name__ == "Circle"]
    assert plot(pts, tris, tmp_path / "e.png", edge=(i, j)).stat().st_size > 1000
    with pytest.raises(UsageError, match="not an edge"):
        figure(pts, tris, edge=(i, i))


def test_cli_plot_counts_the_oracles_edges(tmp_path):
    pytest.importorskip("matplotlib")
    from click.testing import CliRunner

    from delcheck.cli import main

    pts, tris = meshgen.random_delaunay(70, 8)
    tris = meshgen.perturbed(pts, tris, 7, 8)
    path = meshgen.write(tmp_path, pts, tris, "obj")
    expected = len(oracle.non_delaunay_edges(pts, tris))
    i, j = oracle.non_delaunay_edges(pts, tris)[0][0]
    for extra in ([], ["--aggregate"], ["--window", "0.2,0.2,0.6,0.7"], ["--edge", f"{j},{i}"]):
        out = tmp_path / "m.png"
        result = CliRunner().invoke(main, ["plot", str(path), str(out), *extra])
        assert result.exit_code == 0 and result.stdout == ""
        assert result.stderr == f"wrote {out}: {expected} non-Delaunay edges in red\n"
        assert out.read_bytes().startswith(b"\x89PNG")
    result = CliRunner().invoke(main, ["plot", str(path), str(tmp_path / "n.png"), "--edge", f"{i},{i}"])
    assert result.exit_code == 2 and "not an edge" in result.stderr and not (tmp_path / "n.png").exists()
