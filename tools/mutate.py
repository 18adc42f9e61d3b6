#!/usr/bin/env python3
"""Mutation check: does the test suite fail when the code goes wrong where it matters?

Each mutation below is a known-bad edit of delcheck (the exact fallback off,
the float filter's error bound halved, the atomic write made direct, ...). The
tool copies ``src/`` to a scratch directory, applies one mutation there, runs
the tests meant to catch it with ``PYTHONPATH`` pointing at the scratch copy,
and reports the mutation *killed* (some test failed) or *survived*. The
checkout itself is never modified.

    python tools/mutate.py              # every mutation (several minutes: the compiled ones recompile)
    python tools/mutate.py --quick      # the subset .ci/run runs
    python tools/mutate.py --list       # names, one line each
    python tools/mutate.py NAME ...     # only these

It prints ``N/M mutations killed`` and exits 0 only when every mutation run
was killed (and the unmutated scratch copy passed the same tests first).

Each edit is a search/replace that must match *exactly once*: when the code
it targets changes, the tool fails loudly ("stale mutation") instead of
reporting a mutation that silently no longer applies.

Compiled code. Mutations of C sources (``*.c``, ``*.h``) get a fresh
scratch copy, with the project's build files, and the extension is rebuilt
there before the tests run (:func:`rebuild`); the other mutations share one
copy, whose C files are never edited.
To add one, add a ``Mutation`` whose ``edits`` name the C file (the path is
relative to ``src/delcheck``); nothing else is needed unless the build
command changes, in which case change :data:`BUILD_COMMAND`.
"""

from __future__ import annotations

import argparse
import dataclasses
import os
import shlex
import shutil
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
PACKAGE = "delcheck"
COMPILED_SUFFIXES = (".c", ".h", ".cpp", ".pyx")
# Files copied beside src/ when a C extension must be rebuilt in the scratch copy.
BUILD_FILES = ("pyproject.toml", "setup.py", "setup.cfg", "MANIFEST.in", "README.md")
# Run in the scratch root; builds the extension modules into the scratch src/ tree.
BUILD_COMMAND = [sys.executable, "setup.py", "build_ext", "--inplace"]


@dataclass(frozen=True)
class Edit:
    """Replace ``old`` by ``new`` in ``path`` (relative to src/delcheck); ``old`` must occur once."""

    path: str
    old: str
    new: str


@dataclass(frozen=True)
class Mutation:
    """A known-bad change and the tests that must catch it.

    ``tests`` are pytest arguments (node ids, files, ``-k`` expressions), run
    from the repository root. ``quick``: part of the subset .ci/run runs.
    """

    name: str
    what: str
    edits: tuple[Edit, ...]
    tests: tuple[str, ...]
    quick: bool = False
    env: dict = field(default_factory=dict)

    @property
    def compiled(self) -> bool:
        """The mutation edits compiled code: it needs a fresh copy and a build."""
        return any(e.path.endswith(COMPILED_SUFFIXES) for e in self.edits)


T = "tests/"
NUDGED_GRID = T + "test_verify_oracle.py::test_nudged_grid[tenth-x-up]"  # an ulp-nudged copy of an exact grid test
HARD_ORIENT_ROWS = T + "test_predicates_adversarial.py::test_filter_error_bound_is_needed"
CORE_REPAIR = T + "test_core_repair.py"  # repair's C kernels against the Python ones, array for array
# The numpy engine's code runs only where the compiled one is off (verify uses the extension at every size).
NUMPY_ENGINE = {"DELCHECK_ENGINE": "numpy"}

MUTATIONS: tuple[Mutation, ...] = (
    # --- the exact fallback, per predicate and engine ---------------------------------
    Mutation(
        "predicates-incircle-fallback-off",
        "numpy engine: incircle rows the float filter leaves undecided stay 0 (no exact re-evaluation)",
        (
            Edit(
                "predicates.py",
                '        result[undecided] = _exact_rows("incircle", a[undecided], b[undecided], c[undecided], d[undecided])',
                "        pass",
            ),
        ),
        (NUDGED_GRID,),
        quick=True,
        env=NUMPY_ENGINE,
    ),
    Mutation(
        "predicates-orient-fallback-off",
        "numpy engine: orient2d rows the float filter leaves undecided stay 0 (collinear)",
        (
            Edit(
                "predicates.py",
                '        result[undecided] = _exact_rows("orient2d", a[undecided], b[undecided], c[undecided])',
                "        pass",
            ),
        ),
        (HARD_ORIENT_ROWS,),
        quick=True,
        env=NUMPY_ENGINE,
    ),
    Mutation(
        "predicates-orient-undecided-plus-one",
        "numpy engine: undecided orient2d rows answer +1 (counter-clockwise)",
        (
            Edit(
                "predicates.py",
                '        result[undecided] = _exact_rows("orient2d", a[undecided], b[undecided], c[undecided])',
                "        result[undecided] = 1",
            ),
        ),
        (HARD_ORIENT_ROWS,),
        env=NUMPY_ENGINE,
    ),
    Mutation(
        "predicates-orient-scalar-fallback-off",
        "orient2d_scalar (the hull's monotone chain, repair's Python kernels): undecided triples answer 0",
        (
            Edit(
                "predicates.py",
                "    ia = _scalar_integers((ax, ay, bx, by, cx, cy))\n",
                "    return 0\n    ia = _scalar_integers((ax, ay, bx, by, cx, cy))\n",
            ),
        ),
        (HARD_ORIENT_ROWS,),
    ),
    Mutation(
        "predicates-orient-scalar-undecided-plus-one",
        "orient2d_scalar: undecided triples answer +1 (counter-clockwise)",
        (
            Edit(
                "predicates.py",
                "    ia = _scalar_integers((ax, ay, bx, by, cx, cy))\n",
                "    return 1\n    ia = _scalar_integers((ax, ay, bx, by, cx, cy))\n",
            ),
        ),
        (HARD_ORIENT_ROWS,),
    ),
    Mutation(
        "predicates-incircle-scalar-fallback-off",
        "incircle_scalar (repair's Python kernels): quadruples the filter leaves undecided answer 0 (cocircular)",
        (
            Edit(
                "predicates.py",
                "    ia = _scalar_integers((ax, ay, bx, by, cx, cy, dx, dy))\n",
                "    return 0\n    ia = _scalar_integers((ax, ay, bx, by, cx, cy, dx, dy))\n",
            ),
        ),
        (T + "test_predicates_adversarial.py::test_points_nudged_off_exact_circles",),
    ),
    Mutation(
        "pykernels-rebuild-cocircular-in-conflict",
        "numpy engine's rebuild: a point on a triangle's circumcircle conflicts with it (another tie rule than C's)",
        (Edit("_repair_kernels.py", "                if inside > 0:\n", "                if inside >= 0:\n"),),
        (CORE_REPAIR + "::test_rebuild_and_finish_are_c_s",),
    ),
    Mutation(
        "pykernels-ghost-ignores-hull-edge-interior",
        "numpy engine's rebuild: a point inside a hull edge does not conflict with the ghost beyond it",
        (
            Edit(
                "_repair_kernels.py",
                "        return 1 if lo < qx[p] < hi else 0\n",
                "        return 0\n",
            ),
        ),
        (CORE_REPAIR + "::test_rebuild_and_finish_are_c_s",),
    ),
    Mutation(
        "pykernels-lawson-ignores-the-limit",
        "numpy engine's flip loop never stops at its flip limit (repair cannot switch to a rebuild)",
        (
            Edit(
                "_repair_kernels.py",
                "        while sp > 0:\n            if limit >= 0:\n",
                "        while sp > 0:\n            if False:\n",
            ),
        ),
        (CORE_REPAIR + "::test_lawson_writes_what_c_writes",),
    ),
    Mutation(
        "core-incircle-exact-off",
        "C engine: the expansion-arithmetic stage of incircle answers 0 (cocircular)",
        (
            Edit(
                "_core.c",
                "static int incircle_slow(double ax, double ay, double bx, double by, double cx, double cy, double dx, double dy)\n{\n",
                "static int incircle_slow(double ax, double ay, double bx, double by, double cx, double cy, double dx, double dy)\n{\n    return 0;\n",
            ),
        ),
        (T + "test_core.py::test_grid_rectangles_and_quads",),
    ),
    Mutation(
        "core-incircle-exact-off-in-verify",
        "C engine, verify's check: the incircle exact stage answers 0 (the extension's own tests not run)",
        (
            Edit(
                "_core.c",
                "static int incircle_slow(double ax, double ay, double bx, double by, double cx, double cy, double dx, double dy)\n{\n",
                "static int incircle_slow(double ax, double ay, double bx, double by, double cx, double cy, double dx, double dy)\n{\n    return 0;\n",
            ),
        ),
        (NUDGED_GRID, T + "test_fastcheck.py"),
        quick=True,
    ),
    Mutation(
        "core-orient-exact-off",
        "C engine: the expansion-arithmetic stage of orient2d answers 0 (collinear)",
        (
            Edit(
                "_core.c",
                "static int orient2d_slow(double ax, double ay, double bx, double by, double cx, double cy)\n{\n",
                "static int orient2d_slow(double ax, double ay, double bx, double by, double cx, double cy)\n{\n    return 0;\n",
            ),
        ),
        (T + "test_core.py::test_near_collinear",),
    ),
    Mutation(
        "core-orient-undecided-plus-one",
        "C engine: the expansion-arithmetic stage of orient2d answers +1",
        (
            Edit(
                "_core.c",
                "static int orient2d_slow(double ax, double ay, double bx, double by, double cx, double cy)\n{\n",
                "static int orient2d_slow(double ax, double ay, double bx, double by, double cx, double cy)\n{\n    return 1;\n",
            ),
        ),
        (T + "test_core.py::test_near_collinear",),
    ),
    # --- the float filter's error bound --------------------------------------------
    Mutation(
        "predicates-orient-bound-halved",
        "numpy engine: orient2d's float filter trusts determinants above half Shewchuk's bound",
        (
            Edit(
                "predicates.py",
                "_CCW_ERRBOUND_A = (3.0 + 16.0 * _EPS) * _EPS",
                "_CCW_ERRBOUND_A = (3.0 + 16.0 * _EPS) * _EPS / 2",
            ),
        ),
        (HARD_ORIENT_ROWS,),
        env=NUMPY_ENGINE,
    ),
    Mutation(
        "core-orient-bound-halved",
        "C engine: orient2d's float filter trusts determinants above half Shewchuk's bound",
        (
            Edit(
                "_core.c",
                "static const double CCW_ERRBOUND_A = (3.0 + 16.0 * EPS) * EPS;",
                "static const double CCW_ERRBOUND_A = (3.0 + 16.0 * EPS) * EPS / 2;",
            ),
        ),
        (T + "test_core.py::test_filter_constants_are_predicates_constants", HARD_ORIENT_ROWS),
    ),
    # (incircle's bound halved is not in the list: no input is known on which it matters; docs/robustness.md)
    # --- validity ---------------------------------------------------------------
    Mutation(
        "pairing-skips-twin-check",
        "numpy engine: two half-edges on one edge are twins even when they run the same way (a fold)",
        (Edit("mesh.py", "    opposite = start[e1] == end[e2]\n", "    opposite = np.ones(len(e1), dtype=bool)\n"),),
        (T + "test_validity.py",),
        quick=True,
        env=NUMPY_ENGINE,
    ),
    Mutation(
        "core-pairing-skips-twin-check",
        "C engine: the compiled pairing accepts two half-edges running the same way",
        (
            Edit(
                "_core.c",
                "                    if (mate != -1 || (((other ^ word) >> 32) & 1) == 0)",
                "                    if (mate != -1)",
            ),
        ),
        (T + "test_validity_shortcuts.py::test_scan_gives_the_numpy_findings[same-side fold]",),
    ),
    Mutation(
        "hull-accepts-concave",
        "the boundary shortcut takes any boundary loop for the convex hull (concave ones too)",
        (
            Edit(
                "validity.py", "        convex = ((turn > 0) | ((turn == 0) & forward)).all()", "        convex = True"
            ),
        ),
        (T + "test_verify_oracle.py::test_boundary_dent_keeps_its_direction_half_plane",),
        quick=True,
    ),
    # --- constrained mode -------------------------------------------------------
    Mutation(
        "constraint-not-in-mesh-unreported",
        "a constraint that is not an edge of the mesh goes unreported",
        (
            Edit(
                "check.py",
                "        if len(missing):\n            record_missing_constraints(report, missing, n)",
                "        if False:\n            record_missing_constraints(report, missing, n)",
            ),
        ),
        (T + "test_constrained.py::test_constraint_not_in_mesh",),
    ),
    Mutation(
        "invalid-constraints-unchecked",
        "line cells with vertex ids outside the points, or repeating one, are not an error",
        (
            Edit(
                "check.py",
                "    return np.flatnonzero(((segments < 0) | (segments >= n)).any(axis=1) | (segments[:, 0] == segments[:, 1]))",
                "    return np.zeros(0, dtype=np.int64)",
            ),
        ),
        (T + "test_constrained.py::test_invalid_constraints_are_an_error",),
    ),
    Mutation(
        "repair-drops-line-cells",
        "repair --constrained writes no line cells",
        (
            Edit(
                "files.py",
                "        lines=result.lines if constrained else data.lines,",
                "        lines=None,",
            ),
        ),
        (T + "test_constrained.py::test_repair_constrained_writes_the_line_cells_back",),
    ),
    # --- options ----------------------------------------------------------------
    Mutation(
        "cli-drops-input-format",
        "repair reads IN by its extension even when --input-format names the format",
        (
            Edit(
                "cli.py",
                "                input_format=input_format,\n                output_format",
                "                input_format=None,\n                output_format",
            ),
        ),
        (T + "test_cli_repair.py::test_input_format_overrides_the_extension",),
    ),
    Mutation(
        "cli-drops-mesh-format",
        "repair writes OUT by its extension even when --mesh-format names the format",
        (Edit("cli.py", "output_format=mesh_format,", "output_format=None,"),),
        (T + "test_cli_repair.py::test_mesh_format_overrides_the_extension_of_out",),
    ),
    Mutation(
        "cli-drops-merge-duplicates-in-repair",
        "repair ignores --merge-duplicates",
        (
            Edit(
                "cli.py",
                "                merge_duplicates=merge_duplicates,\n                input_format=input_format,",
                "                merge_duplicates=False,\n                input_format=input_format,",
            ),
        ),
        (T + "test_cli_repair.py::test_repair_merge_duplicates",),
    ),
    Mutation(
        "cell-data-float-fill",
        "new triangles get -1, not NaN, in float cell data",
        (Edit("files.py", "            fill = np.nan\n", "            fill = -1\n"),),
        (T + "test_cli_repair.py::test_new_triangles_get_nan_and_zero_cell_data",),
    ),
    Mutation(
        "cell-data-unsigned-fill",
        "new triangles get 1, not 0, in unsigned cell data",
        (Edit("files.py", "            fill = 0\n", "            fill = 1\n"),),
        (T + "test_cli_repair.py::test_new_triangles_get_nan_and_zero_cell_data",),
    ),
    # --- repair, files and signals ----------------------------------------------
    Mutation(
        "repair-skips-self-check",
        "repair's exact self-check reports on the result but never refuses it",
        (
            Edit(
                "_repair/selfcheck.py",
                '    """\n    if hull_keys is not None and result.mode == "delaunay":',
                '    """\n'
                "    result.check = check.verify(result.points, result.triangles, result.lines if len(result.lines) else None,\n"
                "                          mode=result.mode, merge_duplicates=merge_duplicates)\n"
                "    return\n"
                '    if hull_keys is not None and result.mode == "delaunay":',
            ),
        ),
        (T + "test_cli_repair.py::test_failed_self_check_exits_4_and_writes_nothing",),
    ),
    Mutation(
        "write-not-atomic",
        "write_mesh writes straight onto the target instead of a temporary file renamed over it",
        (
            Edit(
                "io.py",
                "        tmp = _create_temp(directory, target.name, _extension_formats(target)[0])",
                "        tmp = target",
            ),
        ),
        (T + "test_io.py::test_failed_write_leaves_target_and_no_temp",),
        quick=True,
    ),
    Mutation(
        "write-not-atomic-staged",
        "the same direct write, caught where repair_file renames its staged file",
        (
            Edit(
                "io.py",
                "        tmp = _create_temp(directory, target.name, _extension_formats(target)[0])",
                "        tmp = target",
            ),
        ),
        (T + "test_repair.py::test_repair_file_writes_during_the_check_and_renames_after",),
    ),
    Mutation(
        "write-not-atomic-slowed-writer",
        "the same direct write, caught by a real interrupt during a slowed write in a subprocess",
        (
            Edit(
                "io.py",
                "        tmp = _create_temp(directory, target.name, _extension_formats(target)[0])",
                "        tmp = target",
            ),
        ),
        (T + "test_cli_repair.py::test_interrupt_during_the_write",),
    ),
    Mutation(
        "interrupt-hold-removed",
        "the CLI no longer holds Ctrl-C and SIGTERM while the library call runs",
        (
            Edit(
                "cli.py",
                "    previous = {sig: signal.signal(sig, hold) for sig in (signal.SIGINT, signal.SIGTERM)}",
                "    previous = {}",
            ),
        ),
        (T + "test_cli.py::test_interrupts_are_held_until_the_job_returns",),
        quick=True,
    ),
    Mutation(
        "sigterm-handler-removed",
        "entry() no longer turns SIGTERM into an interrupt (the default action kills the process)",
        (Edit("cli.py", "    signal.signal(signal.SIGTERM, terminate)\n", ""),),
        (T + "test_cli.py::test_sigterm_outside_the_job_exits_130",),
    ),
    Mutation(
        "interrupt-exit-code",
        "an interrupt leaves with exit 1 (which means 'not Delaunay') instead of 130",
        (Edit("cli.py", "        os._exit(EXIT_INTERRUPTED)", "        os._exit(1)"),),
        (T + "test_cli.py::test_interrupted_verify_exits_130",),
    ),
    Mutation(
        "distributed-claims-kept-home",
        "a partition ships no paired edge to the buckets, so an edge two partitions hold is not seen as non-manifold",
        (
            Edit(
                "distributed/partitions.py",
                "    ship = shared[la] & shared[lb]\n",
                "    ship = shared[la] & ~shared[la]\n",
            ),
        ),
        (T + "test_distributed.py::test_report_equals_in_memory[doubled_triangle]",),
    ),
    Mutation(
        "distributed-constraints-tested",
        "the buckets test constraint edges as if they were free, so fixed edges are reported non-Delaunay",
        (Edit("distributed/partitions.py", "c[i1], c[i2], exempt=fixed)", "c[i1], c[i2], exempt=None)"),),
        (T + "test_distributed.py::test_report_equals_in_memory[fixed_failing_edges]",),
    ),
    Mutation(
        "distributed-exempt-ignored",
        "the client keeps the failing rows of constraint edges paired inside one partition",
        (
            Edit(
                "distributed/passes.py",
                "        kept = ~_member(_edge_keys(lo, hi, n),",
                "        kept = ~_member(_edge_keys(lo, hi, n) * 0 - 1,",
            ),
        ),
        (T + "test_distributed.py::test_report_equals_in_memory[fixed_failing_edges]",),
    ),
)


def copy_tree(dest: Path, with_build_files: bool = False) -> Path:
    """Copy src/ (and the build files) to ``dest``; return the scratch src/ directory."""
    src = dest / "src"
    shutil.copytree(
        ROOT / "src",
        src,
        ignore=shutil.ignore_patterns("__pycache__", "*.so", "*.pyd", "build"),
        copy_function=shutil.copy2,
    )
    if with_build_files:
        for name in BUILD_FILES:
            if (ROOT / name).exists():
                shutil.copy2(ROOT / name, dest / name)
    return src


def apply(src: Path, edits: tuple[Edit, ...]) -> None:
    """Apply the edits to the scratch copy ``src``; each pattern must occur exactly once."""
    for edit in edits:
        path = src / PACKAGE / edit.path
        text = path.read_text()
        count = text.count(edit.old)
        if count != 1:
            raise SystemExit(f"stale mutation: {edit.path}: the pattern occurs {count} times, not once:\n{edit.old}")
        path.write_text(text.replace(edit.old, edit.new))


def restore(src: Path, edits: tuple[Edit, ...]) -> None:
    for edit in edits:
        shutil.copy2(ROOT / "src" / PACKAGE / edit.path, src / PACKAGE / edit.path)


def rebuild(root: Path, env: dict) -> None:
    """Build the extension modules of the scratch copy at ``root`` (BUILD_COMMAND)."""
    done = subprocess.run(BUILD_COMMAND, cwd=root, env=env, capture_output=True, text=True)
    if done.returncode:
        raise SystemExit(f"rebuild failed in {root}:\n{done.stdout[-2000:]}{done.stderr[-2000:]}")


def environment(src: Path) -> dict:
    env = dict(os.environ)
    env["PYTHONPATH"] = str(src) + (os.pathsep + env["PYTHONPATH"] if env.get("PYTHONPATH") else "")
    env["PYTHONDONTWRITEBYTECODE"] = "1"  # no .pyc of a mutant can outlive it
    return env


def imports_from(src: Path, env: dict) -> None:
    """Refuse to go on unless the tests would import the scratch copy (else nothing is tested)."""
    done = subprocess.run(
        [sys.executable, "-c", f"import {PACKAGE}; print({PACKAGE}.__file__)"],
        cwd=ROOT,
        env=env,
        capture_output=True,
        text=True,
    )
    where = Path(done.stdout.strip() or ".").resolve()
    if done.returncode or src.resolve() not in where.parents:
        raise SystemExit(f"the tests would import {PACKAGE} from {where}, not from the scratch copy {src}")


def pytest(tests: tuple[str, ...], env: dict, verbose: bool) -> tuple[int, str]:
    cmd = [sys.executable, "-m", "pytest", "-x", "-q", "-p", "no:cacheprovider", "-o", "addopts=", *tests]
    done = subprocess.run(cmd, cwd=ROOT, env=env, capture_output=True, text=True)
    out = done.stdout + done.stderr
    if verbose:
        print(out)
    return done.returncode, out


def last_line(out: str) -> str:
    lines = [line for line in out.splitlines() if line.strip()]
    return lines[-1].strip("= ") if lines else ""


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("names", nargs="*", help="run only these mutations")
    parser.add_argument("--quick", action="store_true", help="only the quick subset (.ci/run)")
    parser.add_argument("--list", action="store_true", help="list the mutations and exit")
    parser.add_argument("--verbose", "-v", action="store_true", help="show pytest's output")
    parser.add_argument(
        "--tests",
        metavar="ARGS",
        help="pytest arguments (one string) to run instead of each mutation's own: what else kills it?",
    )
    args = parser.parse_args(argv)

    chosen = [m for m in MUTATIONS if (not args.quick or m.quick) and (not args.names or m.name in args.names)]
    if args.tests:
        chosen = [dataclasses.replace(m, tests=tuple(shlex.split(args.tests))) for m in chosen]
    unknown = set(args.names) - {m.name for m in MUTATIONS}
    if unknown:
        parser.error(f"unknown mutations: {', '.join(sorted(unknown))}")
    if args.list:
        for m in chosen:
            print(f"{m.name:40s} {'quick ' if m.quick else ''}{m.what}")
        return 0

    killed = 0
    with tempfile.TemporaryDirectory(prefix="delcheck-mutate-") as tmp:
        tmp = Path(tmp)
        has_c = any(p.suffix in COMPILED_SUFFIXES for p in (ROOT / "src").rglob("*"))
        shared = copy_tree(tmp / "shared", with_build_files=has_c)
        shared_env = environment(shared)
        if has_c:
            rebuild(tmp / "shared", shared_env)
        imports_from(shared, shared_env)
        # The unmutated copy must pass every selected test: a kill means something only then.
        t0 = time.perf_counter()
        selections = list(dict.fromkeys(m.tests for m in chosen))
        # Selections that are only node ids and files run together (one start-up); the others alone.
        plain = tuple(dict.fromkeys(a for t in selections if not any(x.startswith("-") for x in t) for a in t))
        runs = ([plain] if plain else []) + [t for t in selections if any(x.startswith("-") for x in t)]
        for tests in runs:
            code, out = pytest(tests, shared_env, args.verbose)
            if code:
                print(f"the unmutated copy fails {' '.join(tests)}:\n{out[-3000:]}")
                return 2
        print(
            f"baseline: the unmutated copy passes the {len(selections)} selections ({time.perf_counter() - t0:.0f} s)"
        )
        for i, m in enumerate(chosen):
            t = time.perf_counter()
            if m.compiled:
                root = tmp / f"m{i}"
                src = copy_tree(root, with_build_files=True)
                env = environment(src)
                apply(src, m.edits)
                rebuild(root, env)
            else:
                src, env = shared, shared_env
                apply(src, m.edits)
            try:
                env = {**env, **m.env}
                code, out = pytest(m.tests, env, args.verbose)
            finally:
                if m.compiled:
                    shutil.rmtree(root, ignore_errors=True)
                else:
                    restore(src, m.edits)
            # pytest: 1 tests failed; anything else (2 interrupted, 4 usage, 5 nothing collected) is not a kill
            if code == 1:
                killed += 1
                verdict = "killed"
            elif code == 0:
                verdict = "SURVIVED"
            else:
                verdict = f"ERROR (pytest exit {code})"
            print(f"{verdict:9s} {m.name} ({time.perf_counter() - t:.0f} s): {last_line(out)}", flush=True)
            if code not in (0, 1):
                print(out[-3000:])
    print(f"{killed}/{len(chosen)} mutations killed")
    return 0 if killed == len(chosen) else 1


if __name__ == "__main__":
    sys.exit(main())
