"""``delcheck verify`` on a Dask cluster, for meshes one machine cannot hold (the ``dask`` extra).

:func:`verify` takes a path and a ``distributed.Client`` and returns the same
:class:`~delcheck.report.Report` as :func:`delcheck.files.verify_file`. The
workers read the file by ranges (:mod:`delcheck.distributed.readers`); the
client reads its header and small results only. See ``docs/distributed.md``.
"""

from __future__ import annotations

from ..errors import UsageError
from .passes import verify
from .readers import MeshSource, open_source

__all__ = ["verify", "open_source", "MeshSource", "require_dask", "INSTALL_HINT"]

INSTALL_HINT = "pip install 'delcheck[dask]'"


def require_dask() -> None:
    """Raise :class:`~delcheck.errors.UsageError` naming the extra when dask or distributed is missing."""
    try:
        import dask  # noqa: F401
        import distributed  # noqa: F401
    except ImportError:
        raise UsageError(f"the distributed verify needs dask and distributed: {INSTALL_HINT}") from None
