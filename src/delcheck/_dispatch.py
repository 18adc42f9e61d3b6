"""When to use the compiled kernels of :mod:`delcheck._fastcheck`.

Small meshes stay on the numpy paths: numba's import costs more than it saves
there. ``DELCHECK_NUMBA=0`` forces the numpy paths everywhere (they are the
reference the kernels are tested against).
"""

from __future__ import annotations

import os

# Meshes with at least this many triangles use the compiled kernels.
FAST_MIN_TRIANGLES = 200_000


def fast_kernels(n_triangles: int):
    """The :mod:`delcheck._fastcheck` module when it is worth using, else None."""
    if n_triangles < FAST_MIN_TRIANGLES or os.environ.get("DELCHECK_NUMBA", "1") == "0":
        return None
    try:
        from . import _fastcheck
    except ImportError:  # numba missing or broken: the numpy paths are complete
        return None
    return _fastcheck
