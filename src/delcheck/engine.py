"""The engine policy: which kernels run, on how many threads, from what size.

delcheck has two engines with the same results:

* ``"compiled"``: the C extension :mod:`delcheck._core`, built by
  ``pip install .`` when a C compiler is there;
* ``"numpy"``: the numpy paths, the reference the compiled kernels are tested
  against, and what runs when the extension is missing.

The environment is read here, and only here:

* ``DELCHECK_ENGINE=numpy`` forces the numpy engine (any other value, or
  none, means the compiled one when it is built);
* ``DELCHECK_THREADS=k``: the threads of the compiled check (by default 2
  from :data:`THREADS_MIN_TRIANGLES` triangles when the process may run on
  two cores or more, else 1); ``0`` means one,
  and no second thread anywhere (repair's included: see
  :func:`delcheck._repair.cpu.second_core_idle`).

The variables are read at every call, so a change takes effect at the next one.
The command line also sets ``OPENBLAS_NUM_THREADS=1`` for its own process
when it is unset (:func:`single_threaded_blas`).
Repair's kernels are in the extension too; on the numpy engine repair takes
their Python twins from :mod:`delcheck._repair_kernels` (see
delcheck._repair.kernels.kernels).
"""

from __future__ import annotations

import os
from types import ModuleType

__all__ = [
    "engine",
    "core",
    "fast_kernels",
    "threads",
    "threads_setting",
    "single_threaded_blas",
    "engine_versions",
    "COMPILED_MIN_TRIANGLES",
]

ENGINES = ("compiled", "numpy")

# Meshes with at least this many triangles take the compiled check: all of
# them, since the compiled check is the faster one at every size (the
# extension's import is cheap next to numpy's).
COMPILED_MIN_TRIANGLES = 0

# Below this many triangles the compiled check runs in one thread: starting
# and joining a second thread per step costs more than it saves on small meshes.
THREADS_MIN_TRIANGLES = 100_000

# At least this many rows left undecided by a float filter (degenerate input:
# grids, cocircular sets) go to the compiled expansion arithmetic; fewer to
# Python integers, whose per-call set-up is smaller (delcheck.predicates).
COMPILED_EXACT_MIN_ROWS = 64

# Text buffers of at least this many bytes count their tokens with the
# compiled loop; below, numpy's set-up is as cheap (delcheck.formats).
COMPILED_TOKENS_MIN_BYTES = 8_000_000

# Binary PLY files with at least this many faces of varying size walk their
# rows in the compiled loop; fewer, in Python (delcheck.formats.ply).
COMPILED_PLY_WALK_MIN_FACES = 100_000

# The segment-crossing test of the validation decides its candidate pairs in
# blocks of this many, so its memory stays bounded whatever the mesh
# (delcheck.validity).
SEGMENT_PAIRS_PER_BLOCK = 2_000_000

# Repair takes its large-mesh paths from this many triangles: the far-from-Delaunay
# test (a sample, possibly a rebuild in a second thread), the flips' first pass in two
# regions, and the self-check in a second thread beside the write. Smaller meshes flip
# fast anyway.
REPAIR_LARGE_TRIANGLES = 200_000

_core: ModuleType | None = None
_core_missing = False


def core() -> ModuleType | None:
    """:mod:`delcheck._core` when the compiled engine is in use, else None."""
    global _core, _core_missing
    if os.environ.get("DELCHECK_ENGINE", "") == "numpy" or _core_missing:
        return None
    if _core is None:
        try:
            from . import _core as module
        except ImportError:  # not built (no C compiler at install time): the numpy paths are complete
            _core_missing = True
            return None
        _core = module
    return _core


def engine() -> str:
    """The engine in use: ``"compiled"`` or ``"numpy"`` (see the module docstring).

    >>> engine() in ENGINES
    True
    """
    return "compiled" if core() is not None else "numpy"


def fast_kernels(n_triangles: int) -> ModuleType | None:
    """:mod:`delcheck._fastcheck` for a mesh of ``n_triangles`` on the compiled engine, else None."""
    if n_triangles < COMPILED_MIN_TRIANGLES or core() is None:
        return None
    from . import _fastcheck

    return _fastcheck


def threads_setting() -> int | None:
    """``DELCHECK_THREADS`` as a number, or None when it is unset or not a number."""
    wanted = os.environ.get("DELCHECK_THREADS", "")
    return int(wanted) if wanted.isdigit() else None


def threads(n_triangles: int | None = None) -> int:
    """Threads for the compiled check of ``n_triangles``: 2 when this process may run on two cores or more
    and the mesh has at least :data:`THREADS_MIN_TRIANGLES`, else 1.

    ``DELCHECK_THREADS`` sets it (0 means 1); the results never depend on it.
    """
    wanted = threads_setting()
    if wanted is not None:
        return max(1, wanted)
    if n_triangles is not None and n_triangles < THREADS_MIN_TRIANGLES:
        return 1
    try:
        cores = len(os.sched_getaffinity(0))
    except (AttributeError, OSError):  # not Linux
        cores = os.cpu_count() or 1
    return 2 if cores >= 2 else 1


def single_threaded_blas() -> None:
    """Run OpenBLAS, which numpy loads, in one thread in this process, unless the environment says otherwise.

    OpenBLAS starts its threads when numpy is imported, and each spins for a
    while before it sleeps: process time spent in every run, which no kernel
    of delcheck earns back (its one BLAS call is the numpy engine's hull
    projection, points by 16 directions). It must run before numpy is
    imported; only the command line calls it, as it owns its process.
    """
    os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")


def engine_versions() -> list[str]:
    """Lines naming the engine in force and the versions behind it, for ``delcheck --version``.

    Nothing is imported: the extension is looked up, not loaded, and the
    versions come from the installed distributions' metadata.
    """
    from importlib import metadata
    from importlib.util import find_spec

    def version(name: str) -> str | None:
        try:
            return metadata.version(name)
        except metadata.PackageNotFoundError:
            return None

    if os.environ.get("DELCHECK_ENGINE", "") == "numpy":
        state = "numpy (forced by DELCHECK_ENGINE=numpy)"
    elif find_spec("delcheck._core") is None:
        state = "numpy (the C extension delcheck._core is not built)"
    else:
        state = "compiled (the C extension delcheck._core)"
    return [f"numpy {version('numpy')}", f"engine: {state}"]
