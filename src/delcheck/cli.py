"""The command line: parse, call the library, render, exit.

No geometry here. Heavy modules (numpy, meshio, rich) are imported inside the
commands, so ``delcheck --help`` stays fast.

Exit codes (a contract for scripts, see the README):

- 0: Delaunay, in the chosen mode
- 1: a valid triangulation that is not Delaunay
- 2: usage error, or a file that cannot be read or written
- 3: a readable file that is not a valid triangulation
- 4: anything unexpected (a one-line message; the traceback with ``--debug``)
"""

from __future__ import annotations

import json
import os
import sys
from contextlib import contextmanager

import click

from . import __version__
from .errors import EXIT_CLEAN, EXIT_FINDINGS, EXIT_INTERNAL, EXIT_INTERRUPTED, EXIT_INVALID


def _error_line(path, message: str) -> str:
    """One line on stderr naming the file and the problem; returns the line's message."""
    message = " ".join(str(message).split())  # always a single line
    click.echo((f"delcheck: {path}: " if path else "delcheck: ") + message, err=True)
    return message


def _run(path, debug: bool, job):
    """Run ``job()``; any failure becomes one stderr line. Returns (result, exit code or None, message)."""
    from .errors import DelcheckError

    try:
        with _deferred_interrupts():
            return job(), None, None
    except DelcheckError as exc:
        return None, exc.exit_code, _error_line(path, str(exc))
    except (KeyboardInterrupt, click.exceptions.Exit, click.ClickException):
        raise
    except (Exception, SystemExit) as exc:  # noqa: BLE001 - the contract: never a traceback for users
        if _caused_by_interrupt(exc):
            raise KeyboardInterrupt from exc
        if debug:
            import traceback

            traceback.print_exc(file=sys.stderr)
        return None, EXIT_INTERNAL, _error_line(path, f"internal error: {type(exc).__name__}: {exc}")


@contextmanager
def _deferred_interrupts():
    """Hold Ctrl-C and SIGTERM until ``job`` returns, then raise KeyboardInterrupt.

    The library call is never interrupted half-way, so what it writes is
    completed and renamed (files are atomic either way) and nothing is left
    to unwind from inside a kernel.
    """
    import signal
    import threading

    if threading.current_thread() is not threading.main_thread():
        yield
        return
    pending: list[int] = []

    def hold(signum, frame):
        pending.append(signum)

    previous = {sig: signal.signal(sig, hold) for sig in (signal.SIGINT, signal.SIGTERM)}
    try:
        yield
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)
    if pending:
        raise KeyboardInterrupt


def _caused_by_interrupt(exc: BaseException) -> bool:
    """Ctrl-C may surface as another error chained to it (code that catches and raises anew)."""
    seen = set()
    link: BaseException | None = exc
    while link is not None and id(link) not in seen:
        if isinstance(link, KeyboardInterrupt):
            return True
        seen.add(id(link))
        link = link.__cause__ or link.__context__
    return False


def _console():
    """The rich console of text output, coloured as ``--color`` says (auto: a terminal and no NO_COLOR)."""
    from rich.console import Console

    ctx = click.get_current_context(silent=True)
    choice = ctx.meta.get("delcheck.color", "auto") if ctx is not None else "auto"
    if choice == "auto":
        colored = sys.stdout.isatty() and not os.environ.get("NO_COLOR")
    else:
        colored = choice == "always"
    # emoji=False: a report holds no emoji codes, so rich need not load its table of them
    if colored:
        return Console(highlight=False, soft_wrap=True, emoji=False, force_terminal=True, no_color=False)
    return Console(highlight=False, soft_wrap=True, emoji=False, color_system=None)


def _print_version(ctx, param, value):
    """``--version``: delcheck's version and its engine's (without loading the engine)."""
    if not value or ctx.resilient_parsing:
        return
    from .engine import engine_versions

    click.echo(f"delcheck {__version__}")
    for line in engine_versions():
        click.echo(line)
    ctx.exit(EXIT_CLEAN)


@click.group(context_settings={"help_option_names": ["-h", "--help"]})
@click.option(
    "--version",
    is_flag=True,
    expose_value=False,
    is_eager=True,
    callback=_print_version,
    help="Show the versions of delcheck and its engine, and exit.",
)
def main() -> None:
    """Exact Delaunay checks and repairs of 2D triangle meshes.

    \b
    Exit codes: 0 Delaunay, 1 not Delaunay, 2 usage or unreadable file,
    3 not a valid triangulation, 4 internal error.
    """


_FORMAT = click.option(
    "--format",
    "output_format",
    type=click.Choice(["text", "json"]),
    default="text",
    show_default=True,
    help="Report for people (text) or for scripts (one JSON object per file).",
)
_DEBUG = click.option("--debug", is_flag=True, help="Show the traceback of an unexpected error.")
_INPUT_FORMAT = click.option(
    "--input-format",
    metavar="FMT",
    default=None,
    help="meshio format name (or triangle), instead of guessing from the extension; "
    "required for FILE - (standard input).",
)


def _stdin_usage(paths, input_format) -> None:
    """FILE ``-`` is standard input: once only, and only with --input-format (a stream has no extension)."""
    count = sum(1 for p in paths if p == "-")
    if count > 1:
        raise click.UsageError("standard input (-) can be given once only")
    if count and input_format is None:
        raise click.UsageError(
            "FILE - reads standard input: give its format with --input-format (for example --input-format ply)"
        )


@contextmanager
def _readable(path, input_format):
    """``path`` itself, or for ``-`` a temporary copy of standard input (see delcheck.io.stdin_file)."""
    if path != "-":
        yield path
        return
    from typing import BinaryIO, cast

    from .io import stdin_file

    # sys.stdin's bytes; a caller (click's test runner) may have put a binary stream there itself.
    stream = cast(BinaryIO, getattr(sys.stdin, "buffer", sys.stdin))
    with stdin_file(stream, input_format) as copy:
        yield copy


def _color_option(ctx, param, value):
    ctx.meta["delcheck.color"] = value


_COLOR = click.option(
    "--color",
    type=click.Choice(["auto", "always", "never"]),
    default="auto",
    show_default=True,
    expose_value=False,
    callback=_color_option,
    is_eager=True,
    help="Colour in text output: auto is on a terminal unless NO_COLOR is set.",
)


def _default_format() -> str:
    # As yamllint does: annotations are the text format inside GitHub Actions.
    return "github" if os.environ.get("GITHUB_ACTIONS") == "true" else "text"


def _paper_options(command):
    """The readings of the seed paper's method (docs/paper.md), for --method paper only."""
    for option in reversed(
        [
            click.option(
                "--paper-radius",
                type=click.Choice(["printed", "prose", "all"]),
                default=None,
                help="Algorithm 1's radius: printed (with /2, the default), prose (without), all (S' = S).",
            ),
            click.option(
                "--paper-step2",
                type=click.Choice(["gabriel", "printed"]),
                default=None,
                help="Algorithm 2's step 2: gabriel (midpoint of S_p and S'_i, the default) or printed "
                "(midpoint of S_p and S'_j, for all j != i).",
            ),
            click.option(
                "--paper-hull",
                type=click.Choice(["tested", "excluded"]),
                default=None,
                help="excluded: the abstract's rule, no convex hull point in a star (their edges untested).",
            ),
        ]
    ):
        command = option(command)
    return command


def _paper_readings(method, paper_radius, paper_step2, paper_hull) -> dict:
    """The readings given, as keywords of delcheck.paper (which holds the defaults)."""
    given = {"radius": paper_radius, "step2": paper_step2, "hull": paper_hull}
    if method != "paper" and any(v is not None for v in given.values()):
        raise click.UsageError("--paper-radius, --paper-step2 and --paper-hull need --method paper")
    return {k: v for k, v in given.items() if v is not None}


@main.command()
@click.argument("files", nargs=-1, required=True, type=click.Path(dir_okay=True))
@click.option(
    "--constrained/--no-constrained",
    default=False,
    help="Check for a constrained Delaunay triangulation of the mesh's own domain: "
    "boundary edges and line cells are fixed.",
)
@click.option(
    "--conforming/--no-conforming",
    default=False,
    help="Stricter than --constrained, for finite-volume meshes: every interior edge, line cells "
    "included, locally Delaunay, and every boundary edge Gabriel.",
)
@click.option(
    "--merge-duplicates/--no-merge-duplicates",
    default=False,
    help="Weld vertices with identical coordinates first (reported as a finding).",
)
@click.option(
    "--tolerance",
    "tolerance_deg",
    type=click.FloatRange(min=0.0),
    default=None,
    metavar="DEG",
    help="Accept an edge whose opposite angles sum to at most 180 + DEG degrees. Exact by default.",
)
@click.option(
    "--min-angle",
    "min_angle_deg",
    type=click.FloatRange(0.0, 60.0, min_open=True),
    default=None,
    metavar="DEG",
    help="Quality gate: every angle at least DEG degrees (exit 1 otherwise).",
)
@click.option(
    "--max-radius-edge-ratio",
    type=click.FloatRange(min=0.5, min_open=True),
    default=None,
    metavar="R",
    help="Quality gate: every circumradius / shortest edge at most R (exit 1 otherwise).",
)
@click.option(
    "--quality", "show_quality", is_flag=True, help="Report angles and radius-edge ratios (implied by a quality gate)."
)
@click.option(
    "--max-rows",
    type=click.IntRange(min=0),
    default=20,
    show_default=True,
    help="Rows of the non-Delaunay edge table shown in text output (annotations in github output).",
)
@click.option(
    "--method",
    type=click.Choice(["exact", "paper"]),
    default="exact",
    show_default=True,
    help="exact: the empty-circle test of every edge. paper: the seed paper's Algorithms 1-2 "
    "(by default a Gabriel test; see docs/paper.md and the --paper-* readings).",
)
@_paper_options
@click.option(
    "--format",
    "output_format",
    type=click.Choice(["text", "json", "github", "sarif", "junit"]),
    default=None,
    help="text for people (default; github when GITHUB_ACTIONS=true), json (one object per file), "
    "github (workflow annotations), sarif (SARIF 2.1.0) or junit (JUnit XML).",
)
@click.option(
    "--config",
    "config_path",
    type=click.Path(dir_okay=False),
    default=None,
    metavar="PATH",
    help="Read settings from PATH instead of the delcheck.toml or pyproject.toml found upwards.",
)
@click.option("--isolated", is_flag=True, help="Ignore every configuration file.")
@click.option(
    "-q",
    "--quiet",
    count=True,
    help="Only the verdict line per file; -qq: nothing for a clean file (text and github output).",
)
@click.option(
    "--scheduler",
    default=None,
    metavar="ADDRESS",
    help="Check on the Dask cluster whose scheduler is at ADDRESS (tcp://host:8786); the workers read "
    "FILE: a binary PLY or a directory of points.npy, triangles.npy (and lines.npy), a path or an fsspec "
    "URL (s3://bucket/terrain.ply; its options from fsspec's configuration). Needs delcheck[dask].",
)
@click.option(
    "--workers",
    type=click.IntRange(min=1),
    default=None,
    metavar="N",
    help="Check on a local Dask cluster of N worker processes, out of core (see --scheduler).",
)
@click.option(
    "--memory-limit",
    default=None,
    metavar="SIZE",
    help="With --workers: each worker's memory limit (2GB); beyond it, it spills to disk.",
)
@_COLOR
@_INPUT_FORMAT
@_DEBUG
@click.pass_context
def verify(
    ctx,
    files,
    constrained,
    conforming,
    merge_duplicates,
    tolerance_deg,
    min_angle_deg,
    max_radius_edge_ratio,
    show_quality,
    max_rows,
    method,
    paper_radius,
    paper_step2,
    paper_hull,
    output_format,
    config_path,
    isolated,
    quiet,
    scheduler,
    workers,
    memory_limit,
    input_format,
    debug,
):
    """Say exactly whether each FILE is a Delaunay triangulation.

    FILE is any mesh meshio reads (OBJ, PLY, OFF, VTK, MSH, ...), Triangle's
    .ele (with its .node and .poly), a directory of points.npy and
    triangles.npy (and lines.npy), or - for standard input (with
    --input-format). 3D points with varying z are a height field, checked in
    their xy projection.
    Several files get one report each; the exit code is the worst one.
    Defaults come from [tool.delcheck] in pyproject.toml or from delcheck.toml
    (see docs/ci.md); flags override them.
    """
    from .errors import UsageError as InputError
    from .files import verify_file
    from .report import render_json, render_text

    if method == "paper" and (
        constrained
        or conforming
        or tolerance_deg is not None
        or min_angle_deg is not None
        or max_radius_edge_ratio is not None
        or show_quality
    ):
        raise click.UsageError("--method paper has no --constrained, --conforming, --tolerance or quality gates")
    if output_format is None:
        output_format = _default_format()
    config = _load_config(config_path, isolated)
    given = {
        name: value
        for name, value in (
            ("constrained", constrained),
            ("conforming", conforming),
            ("merge-duplicates", merge_duplicates),
            ("tolerance", tolerance_deg),
            ("min-angle", min_angle_deg),
            ("max-radius-edge-ratio", max_radius_edge_ratio),
        )
        if ctx.get_parameter_source(_PARAMETER_OF[name]) not in _NOT_GIVEN
    }
    readings = _paper_readings(method, paper_radius, paper_step2, paper_hull)
    cluster = _dask_cluster(scheduler, workers, memory_limit, method, files, input_format)

    def check(path):
        from .config import filter_findings

        settings = {**config.for_file(path), **given}
        gates = {
            "min_angle_deg": settings.get("min-angle"),
            "max_radius_edge_ratio": settings.get("max-radius-edge-ratio"),
        }
        quality = gates if show_quality or any(v is not None for v in gates.values()) else None
        if cluster is None and _is_url(path):
            raise InputError("URLs are read by the distributed verify only: add --workers N or --scheduler ADDRESS")
        with _readable(path, input_format) as readable:
            if method == "paper":
                if (
                    settings.get("constrained")
                    or settings.get("conforming")
                    or settings.get("tolerance") is not None
                    or quality is not None
                ):
                    raise click.UsageError(
                        "--method paper has no constrained, conforming, tolerance or quality "
                        "gates (set in the configuration file)"
                    )
                from .paper import verify_paper_file

                report = verify_paper_file(
                    readable,
                    merge_duplicates=settings.get("merge-duplicates", False),
                    file_format=input_format,
                    **readings,
                )
            else:
                mode = (
                    "conforming"
                    if settings.get("conforming")
                    else "constrained"
                    if settings.get("constrained")
                    else "delaunay"
                )
                if cluster is not None:
                    report = _verify_on_cluster(cluster, readable, mode, settings, quality)
                else:
                    report = verify_file(
                        readable,
                        mode=mode,
                        merge_duplicates=settings.get("merge-duplicates", False),
                        tolerance_deg=settings.get("tolerance"),
                        file_format=input_format,
                        quality=quality,
                    )
        report.file = str(path)
        if "select" in settings or "ignore" in settings:
            filter_findings(report, select=settings.get("select"), ignore=settings.get("ignore", ()))
        return report

    _stdin_usage(files, input_format)
    outcomes: list = []
    console = None
    for path in files:
        report, code, message = _run(path, debug, lambda path=path: check(path))
        if report is None:
            outcomes.append(_file_error(path, message, code))
            if output_format == "json":
                click.echo(json.dumps({"file": str(path), "error": message, "exit_code": code}))
            elif output_format == "github":
                _echo_nonempty(_render_ci("github", outcomes[-1:], max_rows=max_rows, quiet=quiet))
            continue
        outcomes.append(report)
        if output_format == "json":
            click.echo(render_json(report))
        elif output_format == "github":
            _echo_nonempty(_render_ci("github", [report], max_rows=max_rows, quiet=quiet))
        elif output_format == "text":
            console = console or _console()
            render_text(report, console, max_rows=max_rows, quiet=quiet)
        if not report.valid:
            errors = [f.message for f in report.findings if f.severity == "error"]
            _error_line(path, "not a valid triangulation: " + (errors[0] if errors else "see the report"))
    if cluster is not None:
        cluster[0].close()
    exit_code = max((o.exit_code for o in outcomes), default=EXIT_CLEAN)
    if output_format in ("sarif", "junit"):
        click.echo(_render_ci(output_format, outcomes, max_rows=max_rows, exit_code=exit_code))
    sys.exit(exit_code)


# verify --scheduler / --workers: delcheck.distributed (the dask extra).


def _is_url(path) -> bool:
    """An fsspec URL (``s3://bucket/key``), not a local file that happens to have ``://`` in its name."""
    return "://" in str(path) and not os.path.exists(path)


def _dask_cluster(scheduler, workers, memory_limit, method, files, input_format):
    """``(ExitStack, Client)`` of the cluster of --scheduler / --workers, open; None without them."""
    if scheduler is None and workers is None:
        if memory_limit is not None:
            raise click.UsageError("--memory-limit goes with --workers")
        return None
    if scheduler is not None and (workers is not None or memory_limit is not None):
        raise click.UsageError("--scheduler runs on an existing cluster: no --workers or --memory-limit")
    if method == "paper" or input_format is not None or "-" in files:
        raise click.UsageError("--scheduler/--workers check files by ranges: no --method paper, stdin")
    from contextlib import ExitStack

    from .errors import DelcheckError

    stack = ExitStack()
    try:
        from .distributed.cluster import connect

        client = stack.enter_context(connect(scheduler, workers, memory_limit))
    except DelcheckError as exc:
        stack.close()
        _error_line(None, exc)
        sys.exit(exc.exit_code)
    if sys.stderr.isatty() and scheduler is not None and client.dashboard_link:
        click.echo(f"delcheck: Dask dashboard: {client.dashboard_link}", err=True)
    return stack, client


def _verify_on_cluster(cluster, path, mode, settings, quality):
    from .distributed import verify as distributed_verify

    options = {
        "mode": mode,
        "merge_duplicates": settings.get("merge-duplicates", False),
        "tolerance_deg": settings.get("tolerance"),
        "quality": quality,
    }
    if not sys.stderr.isatty():
        return distributed_verify(path, cluster[1], **options)
    from rich.progress import Progress

    with Progress(console=_console_err(), transient=True) as bar:
        tasks: dict = {}

        def show(stage, done, total):
            if stage not in tasks:
                tasks[stage] = bar.add_task(f"{path}: {stage}", total=total)
            bar.update(tasks[stage], completed=done)

        return distributed_verify(path, cluster[1], **options, progress=show)


def _console_err():
    from rich.console import Console

    return Console(stderr=True)


# Configuration and CI formats (docs/ci.md): the settings a flag overrides,
# and the renderers of delcheck.reporters.
_PARAMETER_OF = {
    "constrained": "constrained",
    "conforming": "conforming",
    "merge-duplicates": "merge_duplicates",
    "tolerance": "tolerance_deg",
    "min-angle": "min_angle_deg",
    "max-radius-edge-ratio": "max_radius_edge_ratio",
}
_NOT_GIVEN = (click.core.ParameterSource.DEFAULT, click.core.ParameterSource.DEFAULT_MAP, None)


def _load_config(config_path, isolated):
    """The configuration in force; a bad file is one stderr line naming it and the key, exit 2."""
    from .config import Config, ConfigError, find_config, load_config

    if isolated:
        if config_path is not None:
            raise click.UsageError("--config and --isolated exclude each other")
        return Config()
    try:
        path = config_path if config_path is not None else find_config()
        return Config() if path is None else load_config(path)
    except ConfigError as exc:
        _error_line(None, exc)
        sys.exit(exc.exit_code)


def _file_error(path, message, code):
    from .reporters import FileError

    return FileError(str(path), message, code)


def _render_ci(output_format, outcomes, *, max_rows, quiet=0, exit_code=EXIT_CLEAN) -> str:
    if output_format == "github":
        from .reporters import github

        return "\n".join(filter(None, (github.render(o, max_rows=max_rows, quiet=quiet) for o in outcomes)))
    if output_format == "sarif":
        from .reporters import sarif

        return sarif.render(outcomes, tool_version=__version__, exit_code=exit_code)
    from .reporters import junit

    return junit.render(outcomes)


def _echo_nonempty(text: str) -> None:
    if text:
        click.echo(text)


@main.command()
@click.argument("file", type=click.Path(dir_okay=True))
@click.argument("vertex", type=int)
@click.option("--merge-duplicates", is_flag=True, help="Weld vertices with identical coordinates first.")
@click.option(
    "--method",
    type=click.Choice(["exact", "paper"]),
    default="exact",
    show_default=True,
    help="paper: also the seed paper's run at VERTEX (S', r, what each step removed).",
)
@_paper_options
@_FORMAT
@_COLOR
@_INPUT_FORMAT
@_DEBUG
def star(
    file, vertex, merge_duplicates, method, paper_radius, paper_step2, paper_hull, output_format, input_format, debug
):
    """Show the star of VERTEX (0-based) in FILE: its link and the verdict on each edge.

    Exit codes as for verify: 0 when every edge of the star is Delaunay,
    1 when one is not (with --method paper: when the paper's method flags one).
    """
    from ._star import inspect_star
    from .files import load_mesh

    readings = _paper_readings(method, paper_radius, paper_step2, paper_hull)

    def job():
        if method == "paper":
            from .paper import inspect_paper_star_file

            return inspect_paper_star_file(
                file, vertex, merge_duplicates=merge_duplicates, file_format=input_format, **readings
            )
        mesh, findings = load_mesh(file, merge_duplicates=merge_duplicates, file_format=input_format)
        if mesh is None:
            return None, findings
        if not 0 <= vertex < mesh.n_points:
            raise click.BadParameter(f"{vertex} is not a vertex id in [0, {mesh.n_points})", param_hint="VERTEX")
        return inspect_star(mesh, vertex), findings

    result, code, message = _run(file, debug, job)
    if result is None:
        sys.exit(code)
    info, findings = result
    if info is None:
        errors = [f.message for f in findings if f.severity == "error"]
        _error_line(file, "not a valid triangulation: " + (errors[0] if errors else "see verify"))
        sys.exit(EXIT_INVALID)
    if method == "paper":
        doc, delaunay = info, all(not e["paper_flagged"] for e in info["edges"])
    else:
        doc, delaunay = info.to_dict(), info.delaunay
    code = EXIT_CLEAN if delaunay else EXIT_FINDINGS
    if output_format == "json":
        click.echo(json.dumps({"file": str(file), **doc, "exit_code": code}))
    elif method == "paper":
        from .report import render_paper_star

        render_paper_star(info, _console())
    else:
        from .report import render_star

        render_star(info, _console())
    sys.exit(code)


@main.command()
@click.argument("file", type=click.Path(dir_okay=True))
@click.argument("out", type=click.Path(dir_okay=False))
@click.option(
    "--star",
    "star_vertex",
    type=int,
    default=None,
    metavar="V",
    help="Highlight the star of vertex V (0-based), like the paper's Figure 2.",
)
@click.option("--repaired", is_flag=True, help="The input and its repair side by side, like Figure 4.")
@click.option("--zoom", is_flag=True, help="Zoom to the non-Delaunay edges.")
@click.option(
    "--window",
    default=None,
    metavar="X0,Y0,X1,Y1",
    callback=lambda c, p, v: _numbers(v, 4, float, p),
    help="Draw only this region, in full detail.",
)
@click.option(
    "--edge",
    default=None,
    metavar="I,J",
    callback=lambda c, p, v: _numbers(v, 2, int, p),
    help="Centre on edge (I, J): its two triangles, the violated circumcircle, the angle excess.",
)
@click.option(
    "--aggregate/--no-aggregate",
    default=None,
    help="Counts per cell instead of edges (default: when edges are too dense to tell apart).",
)
@click.option(
    "--method",
    type=click.Choice(["exact", "paper"]),
    default="exact",
    show_default=True,
    help="Which check marks the edges in red.",
)
@click.option("--merge-duplicates", is_flag=True, help="Weld vertices with identical coordinates first.")
@click.option("--title", default=None, help="A title for the figure.")
@click.option(
    "--min-angle",
    "min_angle_deg",
    type=click.FloatRange(0.0, 60.0, min_open=True),
    default=None,
    metavar="DEG",
    help="Fill the triangles with an angle below DEG degrees in orange.",
)
@click.option(
    "--max-radius-edge-ratio",
    type=click.FloatRange(min=0.5, min_open=True),
    default=None,
    metavar="R",
    help="Fill the triangles whose circumradius / shortest edge exceeds R in orange.",
)
@_INPUT_FORMAT
@_DEBUG
def plot(
    file,
    out,
    star_vertex,
    repaired,
    zoom,
    window,
    edge,
    aggregate,
    method,
    merge_duplicates,
    title,
    min_angle_deg,
    max_radius_edge_ratio,
    input_format,
    debug,
):
    """Draw FILE to OUT (.png, .svg or .pdf) with its non-Delaunay edges in red.

    OUT ending in .html is an interactive report instead: one self-contained
    file, offline, that pans and zooms from the whole mesh to single edges.
    Pictures need matplotlib: pip install 'delcheck[plot]'. Exits 0 once OUT
    is written.
    """

    def job():
        from .plot import plot_file

        return plot_file(
            file,
            out,
            star_vertex=star_vertex,
            repaired=repaired,
            zoom=zoom,
            method=method,
            merge_duplicates=merge_duplicates,
            file_format=input_format,
            title=title,
            window=window,
            edge=edge,
            aggregate=aggregate,
            rows=False,
            min_angle_deg=min_angle_deg,
            max_radius_edge_ratio=max_radius_edge_ratio,
        )

    result, code, _ = _run(file, debug, job)
    if result is None:
        sys.exit(code)
    written, check = result
    quality = getattr(check, "report", check).quality
    below = "" if quality is None else f", {quality.failing_count} triangles below the gate in orange"
    click.echo(f"wrote {written}: {len(check.non_delaunay_edges)} non-Delaunay edges in red{below}", err=True)
    sys.exit(EXIT_CLEAN)


def _numbers(value, count: int, kind, param):
    """``"1,2.5,3,4"`` as a tuple of ``count`` numbers of ``kind`` (a usage error otherwise)."""
    if value is None:
        return None
    try:
        parts = tuple(kind(v) for v in value.split(","))
    except ValueError:
        parts = ()
    if len(parts) != count:
        raise click.BadParameter(f"{value!r} is not {count} comma-separated {kind.__name__}s", param=param)
    return parts


def _same_file(a, b) -> bool:
    import os

    try:
        return os.path.samefile(a, b)
    except OSError:
        return os.path.abspath(a) == os.path.abspath(b)


@main.command()
@click.argument("input_file", metavar="IN", type=click.Path(dir_okay=True))
@click.argument("output_file", metavar="OUT", required=False, type=click.Path(dir_okay=False))
@click.option(
    "--constrained",
    is_flag=True,
    help="Keep boundary edges and line cells: the constrained Delaunay triangulation of the domain.",
)
@click.option(
    "--rebuild",
    is_flag=True,
    help="Ignore the connectivity and build the Delaunay triangulation from the points alone.",
)
@click.option("--merge-duplicates", is_flag=True, help="Weld vertices with identical coordinates first.")
@click.option("--in-place", is_flag=True, help="Allow OUT to be IN (or omit OUT) and replace it atomically.")
@click.option("--dry-run", is_flag=True, help="Repair and report, but write nothing.")
@click.option(
    "--mesh-format", metavar="FMT", default=None, help="meshio format of OUT, instead of guessing from its extension."
)
@_FORMAT
@_COLOR
@_INPUT_FORMAT
@_DEBUG
def repair(
    input_file,
    output_file,
    constrained,
    rebuild,
    merge_duplicates,
    in_place,
    dry_run,
    mesh_format,
    output_format,
    input_format,
    debug,
):
    """Flip IN to the exact Delaunay triangulation of its points and write it to OUT.

    Every vertex is kept in its order with its coordinates (z included) and
    point data; triangles that did not change keep their cell data. OUT's
    format follows its extension (or --mesh-format); OUT.ele writes
    Triangle's .node, .ele (and .poly). The file is written atomically, and
    only after the result passed the exact check. IN - reads standard input
    (with --input-format); IN may be a directory of .npy arrays (OUT is a file).
    """
    if output_file is None and not (in_place or dry_run):
        raise click.UsageError("give OUT, or --in-place to replace IN, or --dry-run")
    _stdin_usage([input_file], input_format)
    if input_file == "-" and in_place:
        raise click.UsageError("--in-place cannot replace standard input (-): give OUT")
    if output_file == "-":
        raise click.UsageError("OUT - : a repair is written to a file, not to standard output")
    if in_place and os.path.isdir(input_file):
        raise click.UsageError(
            f"--in-place: {input_file} is a directory of .npy arrays, which delcheck does not write: give OUT"
        )
    if in_place and output_file is None:
        output_file = input_file
    if output_file is not None and not in_place and input_file != "-" and _same_file(input_file, output_file):
        raise click.UsageError(f"OUT is IN ({output_file}): refusing to overwrite the input without --in-place")

    def job():
        from .files import repair_file

        with _progress(f"repairing {input_file}"), _readable(input_file, input_format) as readable:
            return repair_file(
                readable,
                None if dry_run else output_file,
                mode="constrained" if constrained else "delaunay",
                rebuild=rebuild,
                merge_duplicates=merge_duplicates,
                input_format=input_format,
                output_format=mesh_format,
                name=str(input_file),
            )

    summary, code, _ = _run(input_file, debug, job)
    if summary is None:
        sys.exit(code)
    if output_format == "json":
        click.echo(json.dumps(summary.to_dict()))
    else:
        from .report import render_repair

        render_repair(summary, _console())
    sys.exit(EXIT_CLEAN)


@contextmanager
def _progress(description: str):
    """A spinner on stderr for long work, only when stderr is a terminal."""
    from rich.console import Console

    console = Console(stderr=True)
    if not console.is_terminal:
        yield
        return
    with console.status(description):
        yield


def entry() -> None:
    """The ``delcheck`` console script: :func:`main` with interrupts mapped to exit 130.

    click would report Ctrl-C as exit 1, which means "not Delaunay" here.
    SIGTERM is turned into the same interrupt. During the library call both
    are held until it returns (:func:`_deferred_interrupts`): a write in
    progress is completed and renamed, never left partial.
    """
    import signal

    from .engine import single_threaded_blas

    def terminate(signum, frame):
        raise KeyboardInterrupt

    signal.signal(signal.SIGTERM, terminate)
    single_threaded_blas()
    try:
        try:
            main.main(prog_name="delcheck", standalone_mode=False)
        except SystemExit as done:
            # A SystemExit with a message leaves with status 1, as Python's own does.
            code = done.code if isinstance(done.code, int) else (EXIT_CLEAN if done.code is None else 1)
        else:
            code = EXIT_CLEAN
        # Leave without interpreter finalization: a signal landing there could
        # otherwise turn a finished run into another exit code.
        signal.signal(signal.SIGINT, signal.SIG_IGN)
        signal.signal(signal.SIGTERM, signal.SIG_IGN)
        sys.stdout.flush()
        sys.stderr.flush()
        os._exit(code)
    except (click.exceptions.Abort, KeyboardInterrupt):
        # Files being written were already removed on the way up; leave at once,
        # so a late signal during interpreter shutdown cannot change the exit code.
        _error_line(None, "interrupted")
        sys.stdout.flush()
        sys.stderr.flush()
        os._exit(EXIT_INTERRUPTED)
    except click.ClickException as exc:
        exc.show()
        sys.exit(exc.exit_code)
    except click.exceptions.Exit as exc:
        sys.exit(exc.exit_code)
