"""delcheck: exact, star-based Delaunay verification and repair of 2D triangle meshes.

The library never prints and never exits; :mod:`delcheck.cli` is the command line.
"""

from __future__ import annotations

__version__ = "0.1.0"

__all__ = [
    "__version__",
    "verify",
    "verify_file",
    "Report",
    "star",
    "StarReport",
    "repair",
    "repair_file",
    "RepairResult",
    "RepairReport",
    "testing",
    "strategies",
]


def __getattr__(name: str):
    # Lazy, so `delcheck --help` imports neither numpy nor meshio.
    if name in ("verify", "Report"):
        from . import check

        return getattr(check, name)
    if name in ("star", "StarReport"):
        from . import _star

        return getattr(_star, name)
    if name in ("verify_file", "repair_file", "RepairReport"):
        from . import files

        return getattr(files, name)
    if name in ("repair", "RepairResult"):
        from . import _repair

        return getattr(_repair, name)
    if name in ("testing", "strategies"):  # strategies raises ImportError without hypothesis
        import importlib

        return importlib.import_module(f"{__name__}.{name}")
    raise AttributeError(f"module 'delcheck' has no attribute {name!r}")
