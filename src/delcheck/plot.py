"""Pictures of a triangulation: its non-Delaunay edges, one vertex's star, a repair.

Needs matplotlib, the optional extra ``delcheck[plot]``; it is imported only
when a picture is drawn. Nothing here opens a window or touches pyplot's
global state: figures are plain :class:`matplotlib.figure.Figure` objects
saved by the backend the file extension asks for (Agg for PNG).

The style follows the seed paper's figures: the triangulation in thin grey
lines, non-Delaunay edges in red (its Fig. 3), a vertex's star shaded with its
link in blue (Fig. 2), and input and repaired triangulations side by side
(Fig. 4). Thousands of triangles need thin lines: line widths shrink with the
number of edges, and big meshes are rasterized inside SVG and PDF files so a
100k-triangle picture stays readable and small.
"""

from __future__ import annotations

import importlib.util
import threading
from pathlib import Path

import numpy as np

from .errors import InvalidMeshError, UsageError
from .mesh import unique_edges
from .meshdata import points_array, triangles_array
from .plot_aggregate import new_edges, report_column

__all__ = ["plot", "plot_file", "figure", "FORMATS"]

FORMATS = ("png", "svg", "pdf")
_RASTERIZE_ABOVE = 5000  # edges
_DPI = 150
_AGGREGATE_CELLS = 320  # cells along the longer side of an aggregated view: about 4 pixels each
_GREY, _RED, _BLUE, _GREEN = "0.55", "#d62728", "#1f5fbf", "#2ca02c"
_ORANGE = "#ffb347"  # triangles below a quality gate


def _matplotlib_module():
    if importlib.util.find_spec("matplotlib") is None:
        raise UsageError("matplotlib is not installed: pip install 'delcheck[plot]'")


def _load_matplotlib() -> None:
    try:
        _matplotlib()
    except UsageError:  # said again, in the calling thread, when the picture is drawn
        pass


def _matplotlib():
    try:
        import matplotlib  # noqa: F401
        from matplotlib.collections import LineCollection, PolyCollection
        from matplotlib.figure import Figure
        from matplotlib.lines import Line2D
        from matplotlib.patches import Patch
    except ImportError as exc:
        raise UsageError("matplotlib is not installed: pip install 'delcheck[plot]'") from exc
    return Figure, LineCollection, PolyCollection, Line2D, Patch


def _as_pairs(bad_edges, n: int) -> np.ndarray:
    if bad_edges is None:
        return np.zeros((0, 2), dtype=np.int64)
    if hasattr(bad_edges, "non_delaunay_edges"):  # a Report
        bad_edges = bad_edges.non_delaunay_edges
    if isinstance(bad_edges, list) and bad_edges and isinstance(bad_edges[0], dict):
        # Report rows: read the pairs straight into an array, without a Python list per row.
        pairs = report_column(bad_edges, "edge")
    else:
        rows = [e["edge"] if isinstance(e, dict) else e for e in bad_edges]
        pairs = np.asarray(rows, dtype=np.int64).reshape(-1, 2) if len(rows) else np.zeros((0, 2), dtype=np.int64)
    if len(pairs) and ((pairs < 0) | (pairs >= n)).any():
        raise UsageError(f"bad_edges use vertex ids outside [0, {n})")
    return pairs


def _as_triangles(triangles, n: int, what: str) -> np.ndarray:
    tris = triangles_array(triangles, what=what).astype(np.int64, copy=False)
    if ((tris < 0) | (tris >= n)).any():
        raise InvalidMeshError(f"{what} use vertex ids outside [0, {n})")
    return tris


def _line_width(n_edges: int) -> float:
    # About 0.8 pt for a few hundred edges, down to 0.1 pt at 300k edges.
    return float(np.clip(0.8 * np.sqrt(300.0 / max(n_edges, 1)), 0.1, 0.8))


#: Coordinates are drawn scaled by a power of two when the largest |coordinate| is at least
#: 2**_SCALE_EXPONENT or below 2**-_SCALE_EXPONENT.
_SCALE_EXPONENT = 500


def _drawing_scale(xy: np.ndarray) -> int:
    """The power of two ``k`` to draw ``xy * 2**k`` at, 0 for ordinary coordinates.

    Beyond half the largest float the extent of the points, and the axis
    limits matplotlib differences, overflow; at subnormal scales the margins
    vanish. Scaling by a power of two is exact (bar subnormals, invisible in
    a picture) and changes nothing drawn, the axes having no ticks.

    >>> _drawing_scale(np.array([[1.7e308, -1.7e308], [0.0, 1.0]])), _drawing_scale(np.array([[3.0, 0.5]]))
    (-1024, 0)
    >>> _drawing_scale(np.array([[5e-324, 0.0]])), _drawing_scale(np.zeros((1, 2)))
    (1073, 0)
    """
    finite = xy[np.isfinite(xy)]
    largest = float(np.abs(finite).max()) if finite.size else 0.0
    if largest == 0.0 or 2.0**-_SCALE_EXPONENT <= largest < 2.0**_SCALE_EXPONENT:
        return 0
    return -int(np.frexp(largest)[1])  # largest = f * 2**exponent, 0.5 <= f < 1: drawn at f


def _bbox(xy: np.ndarray) -> tuple[float, float, float, float]:
    return float(xy[:, 0].min()), float(xy[:, 0].max()), float(xy[:, 1].min()), float(xy[:, 1].max())


def _padded(box, margin_of, extent) -> tuple[float, float, float, float]:
    x0, x1, y0, y1 = box
    size = max(x1 - x0, y1 - y0)
    m = max(margin_of * size, 0.03 * extent)
    if m == 0:  # one point: a unit view around it, wider far from the origin (|x| < 2**500 here)
        m = max(1.0, 0.03 * max(abs(x0), abs(x1), abs(y0), abs(y1)))
    return x0 - m, x1 + m, y0 - m, y1 + m


def _draw_panel(ax, xy, tris, *, bad, star_vertex, new_edges, lw, rasterize, parts, highlight=None):
    Figure, LineCollection, PolyCollection, Line2D, Patch = _matplotlib()
    edges = unique_edges(tris)
    if highlight is not None and len(highlight):  # vertex rows of the triangles to fill
        ax.add_collection(
            PolyCollection(
                xy[highlight],
                facecolors=_ORANGE,
                edgecolors="none",
                zorder=1,
                rasterized=len(highlight) > _RASTERIZE_ABOVE,
            )
        )
        parts["highlight"] = True
    if star_vertex is not None:
        star = tris[(tris == star_vertex).any(axis=1)]
        if len(star):
            ax.add_collection(PolyCollection(xy[star], facecolors="#cfe0f7", edgecolors="none", zorder=1))
            parts["star"] = True
    ax.add_collection(
        LineCollection(xy[edges], colors=_GREY, linewidths=lw, zorder=2, rasterized=rasterize, capstyle="round")
    )
    if new_edges is not None and len(new_edges):
        ax.add_collection(
            LineCollection(
                xy[new_edges],
                colors=_GREEN,
                linewidths=max(2.0 * lw, 0.9),
                zorder=3,
                rasterized=len(new_edges) > _RASTERIZE_ABOVE,
            )
        )
        parts["new"] = True
    if star_vertex is not None:
        star = tris[(tris == star_vertex).any(axis=1)]
        if len(star):
            # The link: the edge of each star triangle opposite the vertex.
            rolled = [np.roll(t, -int(np.flatnonzero(t == star_vertex)[0])) for t in star]
            link = np.array([[t[1], t[2]] for t in rolled], dtype=np.int64)
            spokes = np.unique(np.array([[star_vertex, w] for t in rolled for w in t[1:]], dtype=np.int64), axis=0)
            ax.add_collection(
                LineCollection(xy[spokes], colors=_BLUE, linewidths=max(lw, 0.6), zorder=4, linestyles="dotted")
            )
            ax.add_collection(LineCollection(xy[link], colors=_BLUE, linewidths=max(2.5 * lw, 1.2), zorder=4))
            parts["link"] = True
    if len(bad):
        ax.add_collection(
            LineCollection(
                xy[bad], colors=_RED, linewidths=max(2.5 * lw, 1.2), zorder=5, rasterized=len(bad) > _RASTERIZE_ABOVE
            )
        )
        parts["bad"] = True
    if star_vertex is not None:
        ax.plot(
            [xy[star_vertex, 0]],
            [xy[star_vertex, 1]],
            "o",
            color="black",
            markersize=6,
            markerfacecolor="#ffd500",
            zorder=6,
        )
        parts["vertex"] = True
    if len(xy) <= 500:
        used = np.unique(tris) if len(tris) else np.zeros(0, dtype=np.int64)
        ax.plot(xy[used, 0], xy[used, 1], ".", color="0.25", markersize=3 if len(xy) > 100 else 4, zorder=3)
    ax.set_aspect("equal")
    ax.set_xticks([])
    ax.set_yticks([])
    for spine in ax.spines.values():
        spine.set_color("0.85")


def _parse_limits(window, what="window"):
    try:
        x0, y0, x1, y1 = (float(v) for v in window)
    except (TypeError, ValueError) as exc:
        raise UsageError(f"{what} must be four numbers X0,Y0,X1,Y1") from exc
    if not (np.isfinite([x0, y0, x1, y1]).all() and x0 < x1 and y0 < y1):
        raise UsageError(f"{what} must have X0 < X1 and Y0 < Y1, finite")
    return x0, x1, y0, y1


def _finding_vertices(findings, n: int) -> np.ndarray:
    """Vertices named by warning and error findings (unused points, overlaps, ...): where a finding is."""
    named: list[int] = []
    for f in findings or ():
        if getattr(f, "severity", None) in ("warning", "error"):
            named.extend(f.vertices)
    ids = np.unique(np.asarray(named, dtype=np.int64))
    return ids[(ids >= 0) & (ids < n)]


def figure(
    points,
    triangles,
    *,
    bad_edges=None,
    star_vertex=None,
    repaired_triangles=None,
    zoom=False,
    title=None,
    window=None,
    edge=None,
    findings=None,
    aggregate=None,
    highlight_triangles=None,
    highlight_label="below the quality gate",
):
    """The picture :func:`plot` saves, as a matplotlib Figure (to adjust before saving).

    Parameters are those of :func:`plot`, without the output path.

    Returns
    -------
    matplotlib.figure.Figure
        One axes, or two (input, repaired) with ``repaired_triangles``, plus a
        colour bar for each aggregated panel. Its data coordinates are the
        points', scaled by a power of two when the largest |coordinate| is at
        least 2**500 or below 2**-500 (matplotlib overflows on an extent
        beyond the largest float).
    """
    from . import plot_aggregate as agg

    Figure, LineCollection, PolyCollection, Line2D, Patch = _matplotlib()
    xy = points_array(points, dims=(2, 3))
    xy = np.ascontiguousarray(xy[:, :2])
    n = len(xy)
    tris = _as_triangles(triangles, n, "triangles")
    detail = None
    if edge is not None:
        from .validity import validate

        validation = validate(xy, tris)
        if not validation.valid:
            raise InvalidMeshError("--edge needs a valid triangulation")
        detail = agg.edge_detail(validation.mesh, tris, *edge)
    scale = _drawing_scale(xy)
    if scale:
        xy = np.ldexp(xy, scale)
    bad = _as_pairs(bad_edges, n)
    highlight = None
    if highlight_triangles is not None:
        highlight = np.asarray(highlight_triangles, dtype=np.int64).reshape(-1)
        if len(highlight) and not ((highlight >= 0) & (highlight < len(tris))).all():
            raise UsageError(f"highlighted triangles must be triangle ids in [0, {len(tris)})")
    highlight_rows = None if highlight is None else tris[highlight]
    if star_vertex is not None:
        star_vertex = int(star_vertex)
        if not 0 <= star_vertex < n:
            raise UsageError(f"star vertex {star_vertex} is not a vertex id in [0, {n})")
    marked = _finding_vertices(findings, n)
    panels = [("input" if repaired_triangles is not None else None, tris, bad, None)]
    if repaired_triangles is not None:
        rep = _as_triangles(repaired_triangles, n, "repaired_triangles")
        panels.append(("repaired (Delaunay)", rep, np.zeros((0, 2), dtype=np.int64), new_edges(tris, rep, n)))

    finite = np.isfinite(xy).all(axis=1)
    shown = xy[finite] if finite.any() else np.zeros((1, 2))
    extent = max(np.ptp(shown[:, 0]), np.ptp(shown[:, 1]), 0.0)
    full = _padded(_bbox(shown), 0.03, extent)
    limits = full
    if detail is not None:
        corners = xy[list(detail.edge) + detail.opposite]
        cx, cy, r = (np.ldexp(v, scale) for v in detail.circle)
        x0, x1, y0, y1 = _bbox(corners)
        size = max(x1 - x0, y1 - y0)
        if np.isfinite(r) and r < 4 * size:  # the whole circle, unless it is far larger than the edge
            x0, x1, y0, y1 = min(x0, cx - r), max(x1, cx + r), min(y0, cy - r), max(y1, cy + r)
        limits = _padded((x0, x1, y0, y1), 0.15, 0.0)
    elif window is not None:
        x0, x1, y0, y1 = _parse_limits(window)
        limits = tuple(np.ldexp(v, scale) for v in (x0, x1, y0, y1))
    elif zoom:
        focus, zscale = None, 0.0
        if len(bad):
            focus = xy[bad.reshape(-1)]
            zscale = float(np.hypot(*(xy[bad[:, 0]] - xy[bad[:, 1]]).T).max())
        elif star_vertex is not None:
            around = np.unique(tris[(tris == star_vertex).any(axis=1)])
            focus = xy[around] if len(around) else xy[[star_vertex]]
            zscale = 0.5 * float(np.hypot(*(focus - xy[star_vertex]).T).max())
        if focus is not None:
            x0, x1, y0, y1 = _bbox(focus)
            m = max(0.1 * max(x1 - x0, y1 - y0), zscale, 1e-9 * extent)
            if m > 0:  # m == 0: every point coincides (an invalid mesh), nothing to zoom to
                limits = (max(x0 - m, full[0]), min(x1 + m, full[1]), max(y0 - m, full[2]), min(y1 + m, full[3]))

    view = (limits[0], limits[2], limits[1], limits[3])  # (x0, y0, x1, y1)
    cropped = limits != full
    shown_panels = []
    for name, t, b, new in panels:
        if cropped:  # draw only what the view may show: a window of a 1M mesh is small
            t = t[agg.in_view(xy, t, view)]
            b = b[agg.in_view(xy, b, view)] if len(b) else b
            new = new[agg.in_view(xy, new, view)] if new is not None and len(new) else new
        shown_panels.append((name, t, b, new))
    if cropped and highlight_rows is not None:
        highlight_rows = highlight_rows[agg.in_view(xy, highlight_rows, view)]
    # A triangulation has about 1.5 edges per triangle: enough to decide without listing them.
    estimated_edges = max(int(1.5 * len(t)) for _, t, _, _ in shown_panels)
    side = 6.0 if estimated_edges < 20000 else 9.0
    if aggregate is None:
        aggregate = detail is None and estimated_edges > agg.AGGREGATE_ABOVE * (side * _DPI) ** 2
    n_edges = 0 if aggregate else max(len(unique_edges(t)) for _, t, _, _ in shown_panels)
    lw = _line_width(n_edges)
    rasterize = n_edges > _RASTERIZE_ABOVE
    fig = Figure(figsize=(side * len(panels) + (1.0 if aggregate else 0.0), side + 0.6), layout="constrained")
    parts: dict[str, bool] = {}
    for k, (name, t, b, new) in enumerate(shown_panels):
        ax = fig.add_subplot(1, len(panels), k + 1)
        if aggregate:
            _draw_aggregated(
                fig,
                ax,
                xy,
                t,
                b if new is None else new,
                marked,
                view,
                scale,
                what="edge new in the repair" if new is not None else "non-Delaunay edge",
                parts=parts,
            )
        else:
            _draw_panel(
                ax,
                xy,
                t,
                bad=b,
                star_vertex=star_vertex,
                new_edges=new,
                lw=lw,
                rasterize=rasterize,
                parts=parts,
                highlight=highlight_rows if k == 0 else None,
            )
            if len(marked) and k == 0:
                ax.plot(xy[marked, 0], xy[marked, 1], "s", color=_BLUE, markersize=3, zorder=6)
                parts["marked"] = True
        if detail is not None and k == 0:
            _draw_edge_detail(ax, xy, tris, detail, scale, parts)
        ax.set_xlim(limits[0], limits[1])
        ax.set_ylim(limits[2], limits[3])
        if name:
            ax.set_title(name, fontsize=11)
    if title:
        fig.suptitle(title, fontsize=13)
    handles = [Line2D([], [], color=_GREY, linewidth=1.0, label="triangulation")]
    if aggregate:
        handles = [Patch(facecolor="0.8", label="vertices per cell (light to dark grey)")]
    if parts.get("bad") and not aggregate:
        handles.append(Line2D([], [], color=_RED, linewidth=2.0, label=f"non-Delaunay edge ({len(bad)})"))
    elif parts.get("bad"):
        handles.append(Patch(facecolor="#cc4778", label=f"non-Delaunay edges per cell ({len(bad)} in all)"))
    if parts.get("highlight"):
        handles.append(Patch(facecolor=_ORANGE, label=f"{highlight_label} ({len(highlight)})"))
    if parts.get("star"):
        handles.append(Patch(facecolor="#cfe0f7", label=f"star of vertex {star_vertex}"))
    if parts.get("link"):
        handles.append(Line2D([], [], color=_BLUE, linewidth=2.0, label="its link"))
    if parts.get("new") and not aggregate:
        handles.append(Line2D([], [], color=_GREEN, linewidth=2.0, label="edge new in the repair"))
    if parts.get("marked"):
        handles.append(
            Line2D(
                [],
                [],
                color=_BLUE,
                marker="s",
                linestyle="none",
                markersize=4,
                label=f"vertex named by a finding ({len(marked)})",
            )
        )
    if parts.get("clusters"):
        handles.append(Patch(facecolor="none", edgecolor="black", label="worst clusters, numbered"))
    if parts.get("circle"):
        handles.append(Line2D([], [], color="black", linestyle="--", linewidth=1.0, label="violated circumcircle"))
    fig.legend(handles=handles, loc="outside lower center", ncol=len(handles), frameon=False, fontsize=9)
    return fig


def _draw_aggregated(fig, ax, xy, tris, highlight, marked, view, scale, *, what, parts):
    """Counts per cell: triangles in light grey, ``highlight`` edges in colour, the worst clusters named."""
    from matplotlib.colors import LogNorm
    from matplotlib.patches import Rectangle

    from . import plot_aggregate as agg
    from .check import edge_midpoints

    # About ten highlighted edges per cell on average, between 64 and 320 cells (4 pixels) a side.
    cells = int(np.clip(np.sqrt(len(highlight) / 10.0), 64, _AGGREGATE_CELLS))
    shape = agg.grid_shape(view, cells)
    extent = (view[0], view[2], view[1], view[3])
    # The mesh's density is its vertices' (the points of a triangulation; unused points are marked apart).
    density = agg.cell_counts(xy, view, shape).astype(np.float64) if len(tris) else np.zeros(shape)
    top = float(np.percentile(density[density > 0], 99)) if (density > 0).any() else 1.0
    density[density == 0] = np.nan  # NaN is drawn transparent
    # Light: the densest cells reach only a light grey, so the colours above stay readable.
    ax.imshow(
        density,
        origin="lower",
        extent=extent,
        cmap="Greys",
        vmin=0,
        vmax=3.0 * top,
        interpolation="nearest",
        zorder=1,
        aspect="auto",
    )
    cw, ch = (view[2] - view[0]) / shape[1], (view[3] - view[1]) / shape[0]
    unit = 2.0**-scale
    if len(highlight):
        counts = agg.cell_counts(edge_midpoints(xy, highlight[:, 0], highlight[:, 1]), view, shape)
        shown = counts.astype(np.float64)
        shown[counts == 0] = np.nan
        image = ax.imshow(
            shown,
            origin="lower",
            extent=extent,
            cmap="plasma_r",
            norm=LogNorm(vmin=1, vmax=max(2, counts.max())),
            interpolation="nearest",
            zorder=2,
            aspect="auto",
        )
        bar = fig.colorbar(image, ax=ax, shrink=0.8, pad=0.01)
        bar.set_label(f"{what}s per cell ({_fmt(cw * unit)} × {_fmt(ch * unit)})", fontsize=9)
        parts["bad" if what == "non-Delaunay edge" else "new"] = True
        lines = []
        for rank, c in enumerate(agg.worst_clusters(counts, view, k=5), start=1):
            x0, y0, x1, y1 = c.bounds
            ax.add_patch(Rectangle((x0, y0), x1 - x0, y1 - y0, fill=False, edgecolor="black", linewidth=1.0, zorder=4))
            ax.annotate(
                str(rank),
                (x1, y1),
                xytext=(2, 2),
                textcoords="offset points",
                fontsize=9,
                fontweight="bold",
                zorder=5,
                bbox={"boxstyle": "round,pad=0.15", "facecolor": "white", "edgecolor": "none", "alpha": 0.8},
            )
            lines.append(f"{rank}: {c.count} at ({_fmt(c.x * unit)}, {_fmt(c.y * unit)})")
            parts["clusters"] = True
        if lines:
            ax.text(
                0.01,
                0.99,
                f"densest {what}s\n" + "\n".join(lines),
                transform=ax.transAxes,
                va="top",
                ha="left",
                fontsize=8,
                family="monospace",
                zorder=6,
                bbox={"boxstyle": "round", "facecolor": "white", "edgecolor": "0.7", "alpha": 0.9},
            )
    if len(marked):
        inside = marked[agg.in_view(xy, marked[:, None], view)]
        ax.plot(xy[inside, 0], xy[inside, 1], "s", color=_BLUE, markersize=2, zorder=3, rasterized=True)
        parts["marked"] = True
    ax.set_aspect("equal")
    ax.set_xticks([])
    ax.set_yticks([])
    for spine in ax.spines.values():
        spine.set_color("0.85")


def _fmt(v: float) -> str:
    return f"{v:.4g}"


def _draw_edge_detail(ax, xy, tris, detail, scale, parts):
    """The edge's triangles shaded, the edge in red, the circle through i, j and the first opposite vertex."""
    Figure, LineCollection, PolyCollection, Line2D, Patch = _matplotlib()
    from matplotlib.patches import Circle

    i, j = detail.edge
    ax.add_collection(PolyCollection(xy[tris[detail.triangles]], facecolors="#fde3c8", edgecolors="none", zorder=1.5))
    ax.plot(xy[[i, j], 0], xy[[i, j], 1], color=_RED if not detail.delaunay else _GREEN, linewidth=3, zorder=7)
    cx, cy, r = (np.ldexp(v, scale) for v in detail.circle)
    if np.isfinite(r) and not detail.boundary:
        ax.add_patch(Circle((cx, cy), r, fill=False, linestyle="--", edgecolor="black", linewidth=1.0, zorder=7))
        parts["circle"] = True
    for v in list(detail.edge) + detail.opposite:
        ax.plot([xy[v, 0]], [xy[v, 1]], "o", color="black", markersize=5, zorder=8)
        ax.annotate(str(v), (xy[v, 0], xy[v, 1]), xytext=(4, 4), textcoords="offset points", fontsize=10, zorder=8)
    tri_ids = ", ".join(str(t) for t in detail.triangles)
    if detail.boundary:
        verdict = "a boundary edge: nothing lies across it"
    elif detail.delaunay:
        verdict = f"Delaunay: angle excess {detail.angle_excess_deg:.4g}°"
    else:
        verdict = (
            f"not Delaunay: angle excess {detail.angle_excess_deg:.4g}°; vertex {detail.opposite[1]} is "
            f"inside the circle through {i}, {j}, {detail.opposite[0]}"
        )
    ax.text(
        0.01,
        0.01,
        f"edge ({i}, {j}), triangles {tri_ids}\n{verdict}",
        transform=ax.transAxes,
        va="bottom",
        ha="left",
        fontsize=9,
        zorder=9,
        bbox={"boxstyle": "round", "facecolor": "white", "edgecolor": "0.7", "alpha": 0.9},
    )


def plot(
    points,
    triangles,
    out_path,
    *,
    bad_edges=None,
    star_vertex=None,
    repaired_triangles=None,
    zoom=False,
    title=None,
    window=None,
    edge=None,
    findings=None,
    aggregate=None,
    highlight_triangles=None,
) -> Path:
    """Draw a triangulation to a PNG, SVG or PDF file.

    Parameters
    ----------
    points : array_like of float64, shape (n, 2) or (n, 3)
        Only x and y are drawn.
    triangles : array_like of int, shape (m, 3)
    out_path : str or os.PathLike
        The format comes from the extension: ``.png``, ``.svg`` or ``.pdf``.
        Written atomically (a temporary file in the same directory, then
        renamed), so a reader never sees half a picture.
    bad_edges : optional
        Edges to draw in red: an array of vertex pairs, the
        ``non_delaunay_edges`` rows of a :class:`~delcheck.report.Report`, or
        the report itself.
    star_vertex : int, optional
        Shade this vertex's star, draw its link in blue and mark it.
    repaired_triangles : array_like of int, shape (m', 3), optional
        A second panel to the right with this triangulation of the same
        points; its edges that are not input edges are drawn in green.
    zoom : bool
        Zoom to the bounding box of ``bad_edges`` (with a margin), or to the
        star of ``star_vertex`` when there are none.
    title : str, optional
    window : (x0, y0, x1, y1), optional
        Draw this region only (what the view may show is selected first, so a
        window of a huge mesh is quick and drawn in full detail).
    edge : (i, j), optional
        Centre on this edge of a valid mesh: its triangles shaded, the
        circle through ``i``, ``j`` and the first opposite vertex dashed, the
        vertex ids, the exact verdict and the angle excess.
    findings : list of Finding, optional
        Vertices named by warning and error findings are marked in blue.
    aggregate : bool, optional
        Draw counts per cell instead of edges (triangles in grey, the red
        edges as a colour map with a colour bar, the five densest places
        boxed, numbered and listed with counts and coordinates). By default
        a view is aggregated when it holds more than
        :data:`delcheck.plot_aggregate.AGGREGATE_ABOVE` edges per pixel.
    highlight_triangles : array_like of int, optional
        Triangle ids (rows of ``triangles``) to fill in orange, e.g. those
        below a quality gate (:attr:`delcheck.quality.Quality.failing_ids`).

    Returns
    -------
    pathlib.Path
        ``out_path``.

    Raises
    ------
    delcheck.errors.UsageError
        matplotlib is missing, the extension is not png/svg/pdf, or an
        argument is out of range (``edge`` not an edge of the mesh).
    delcheck.errors.InvalidMeshError
        Triangles use vertex ids outside the points; ``edge`` on an invalid mesh.
    delcheck.errors.WriteError
        The file cannot be written.
    """
    out = Path(out_path)
    fmt = out.suffix.lower().lstrip(".")
    if fmt not in FORMATS:
        raise UsageError(f"cannot tell the picture format from {str(out)!r}: use a .png, .svg or .pdf name")
    fig = figure(
        points,
        triangles,
        bad_edges=bad_edges,
        star_vertex=star_vertex,
        repaired_triangles=repaired_triangles,
        zoom=zoom,
        title=title,
        window=window,
        edge=edge,
        findings=findings,
        aggregate=aggregate,
        highlight_triangles=highlight_triangles,
    )
    # zlib level 3 instead of 6: a big picture is written faster, for a slightly larger file.
    extra = {"pil_kwargs": {"compress_level": 3}} if fmt == "png" else {}
    from .io import write_atomic

    return write_atomic(out, lambda handle: fig.savefig(handle, format=fmt, dpi=_DPI, metadata=_metadata(fmt), **extra))


def plot_file(
    path,
    out_path,
    *,
    star_vertex=None,
    repaired=False,
    zoom=False,
    method="exact",
    merge_duplicates=False,
    file_format=None,
    title=None,
    window=None,
    edge=None,
    aggregate=None,
    rows=True,
    min_angle_deg=None,
    max_radius_edge_ratio=None,
):
    """Read a mesh file, check it, and :func:`plot` it, or write an HTML report (``delcheck plot``).

    Parameters
    ----------
    path : str or os.PathLike
        Any mesh file :func:`delcheck.io.read_mesh` reads; 3D height fields
        are drawn in their xy projection.
    out_path : str or os.PathLike
        ``.png``, ``.svg`` or ``.pdf``; or ``.html`` for the interactive
        report of :func:`delcheck.html_report.write_report` (which needs no
        matplotlib).
    star_vertex : int, optional
        As for :func:`plot`.
    repaired : bool
        Add a second panel with :func:`delcheck.repair` of the mesh
        (in the HTML report: a layer with the edges new in the repair).
    zoom, window, edge, aggregate
        As for :func:`plot`; not for HTML, whose view is the reader's to move.
    method : {"exact", "paper"}
        Which check marks the red edges: :func:`delcheck.check.verify` or the
        seed paper's :func:`delcheck.paper.verify_paper`.
    merge_duplicates : bool
        Passed to the check and the repair.
    file_format : str, optional
        A meshio format name, instead of guessing from the extension.
    title : str, optional
        Default: the file name and the verdict.
    min_angle_deg, max_radius_edge_ratio : float, optional
        Quality gates (:func:`delcheck.quality.assess`): the triangles of a
        valid mesh that fail them are filled in orange, and the report gets
        its ``quality``.
    rows : bool
        With False, a picture of the exact check is drawn from
        :func:`delcheck.plot_aggregate.picture_check` instead of
        :func:`delcheck.check.verify`: the same verdict and edges, without
        the report's per-edge rows (most of the time of a check with 300k
        non-Delaunay edges). ``delcheck plot`` uses it.

    Returns
    -------
    (pathlib.Path, Report or PictureCheck)
        The file written, and the check whose edges are drawn in red (an
        invalid mesh is drawn without red edges): a
        :class:`~delcheck.plot_aggregate.PictureCheck` when ``rows`` is False
        and a picture of the exact check is drawn, else the Report.

    Raises
    ------
    delcheck.errors.UsageError
        matplotlib missing, bad format or method, the repair is not
        available, or an option the format has not.
    delcheck.errors.ReadError
        The mesh file cannot be read.
    delcheck.errors.InvalidMeshError
        ``repaired`` or ``edge`` on a mesh the repair refuses (e.g. not a
        valid triangulation).
    delcheck.errors.WriteError
        The picture cannot be written.
    """
    if method not in ("exact", "paper"):
        raise UsageError(f"method must be 'exact' or 'paper', not {method!r}")
    out = Path(out_path)
    fmt = out.suffix.lower().lstrip(".")
    html = fmt in ("html", "htm")
    if not html and fmt not in FORMATS:
        raise UsageError(f"cannot tell the picture format from {str(out)!r}: use a .png, .svg, .pdf or .html name")
    if html and (zoom or window is not None or edge is not None or aggregate is not None or star_vertex is not None):
        raise UsageError(
            "--zoom, --window, --edge, --star and --aggregate are for pictures; the HTML report pans, "
            "zooms and searches"
        )
    if not html:
        _matplotlib_module()  # fail before reading and checking when matplotlib is missing
        # matplotlib's own modules load (pure Python, slow to import) while the mesh is read and checked.
        threading.Thread(target=_load_matplotlib, name="delcheck-matplotlib", daemon=True).start()
    if window is not None:
        _parse_limits(window)  # before the mesh is read
    from .io import project_to_plane, read_mesh

    data = read_mesh(path, file_format=file_format)
    projection = project_to_plane(data.points)
    xy = projection.xy
    check = None
    if method == "paper":
        from .paper import verify_paper

        report = verify_paper(xy, data.triangles, file=str(path), merge_duplicates=merge_duplicates)
    elif not rows and not html:
        from .plot_aggregate import picture_check

        check = picture_check(
            xy, data.triangles, merge_duplicates=merge_duplicates, file=str(path), projection=projection.kind
        )
        report = check.report
    else:
        from .check import verify

        report = verify(
            xy, data.triangles, file=str(path), merge_duplicates=merge_duplicates, projection=projection.kind
        )
    bad = check.non_delaunay_edges if check is not None else report
    n_bad = len(check.non_delaunay_edges) if check is not None else len(report.non_delaunay_edges)
    highlight = None
    if report.valid and (min_angle_deg is not None or max_radius_edge_ratio is not None):
        from .quality import assess

        report.quality = assess(
            xy, data.triangles, min_angle_deg=min_angle_deg, max_radius_edge_ratio=max_radius_edge_ratio
        )
        highlight = report.quality.failing_ids
    repaired_triangles = None
    if repaired:
        try:
            from ._repair import repair
        except ImportError as exc:
            raise UsageError(f"the repair is not available: {exc}") from exc
        repaired_triangles = repair(xy, data.triangles, merge_duplicates=merge_duplicates).triangles
    if title is None:
        name = Path(str(path)).name
        if not report.valid:
            title = f"{name}: not a valid triangulation"
        elif report.delaunay:
            title = f"{name}: Delaunay"
        else:
            title = f"{name}: {n_bad} non-Delaunay edges" + (" (paper's method)" if method == "paper" else "")
    if html:
        from .html_report import write_report

        written = write_report(
            out,
            xy,
            data.triangles,
            report,
            lines=data.lines,
            repaired_triangles=repaired_triangles,
            title=title,
            method=method,
        )
        return written, report
    written = plot(
        xy,
        data.triangles,
        out,
        bad_edges=bad if report.valid else None,
        star_vertex=star_vertex,
        repaired_triangles=repaired_triangles,
        zoom=zoom,
        title=title,
        window=window,
        edge=edge,
        findings=report.findings,
        aggregate=aggregate,
        highlight_triangles=highlight,
    )
    return written, (check if check is not None else report)


def _metadata(fmt: str) -> dict:
    # Reproducible files: no creation date (SVG, PDF), no software version (PNG).
    if fmt == "svg":
        return {"Date": None}
    if fmt == "pdf":
        return {"CreationDate": None}
    return {"Software": None}
