"""Which engine the tests expect to find: a missing compiled engine fails them, unless told otherwise.

``DELCHECK_EXPECT_ENGINE=compiled`` (the default: ``pip install .`` builds
the C extension where a compiler is, and .ci/run sets it explicitly) makes
every test of the compiled kernels import them for real (the extension
``delcheck._core``), so a broken or missing build fails the suite instead of
skipping it, and :func:`test_fastcheck.test_the_compiled_engine_is_there`
and :func:`test_engine.test_the_build_made_the_extension_when_ci_asks_for_it`
check that delcheck's engine policy finds it. ``DELCHECK_EXPECT_ENGINE=numpy``
is for an environment without it: those tests are then skipped, visibly.
"""

from __future__ import annotations

import importlib
import os

import pytest

EXPECTED = os.environ.get("DELCHECK_EXPECT_ENGINE", "compiled")
if EXPECTED not in ("compiled", "numpy"):
    raise ValueError(f"DELCHECK_EXPECT_ENGINE must be 'compiled' or 'numpy', not {EXPECTED!r}")


def compiled_module(name: str):
    """Import ``name`` (a module of the compiled engine); skip only when the numpy engine is expected."""
    if EXPECTED == "compiled":
        return importlib.import_module(name)
    try:
        return importlib.import_module(name)
    except ImportError as exc:  # not only ModuleNotFoundError: a broken build raises ImportError too
        pytest.skip(f"DELCHECK_EXPECT_ENGINE=numpy and {name} does not import: {exc}", allow_module_level=True)
