"""A ``distributed.Client`` for the command line: an existing scheduler, or a local cluster."""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager

from ..errors import UsageError

__all__ = ["connect"]


@contextmanager
def connect(scheduler: str | None = None, workers: int | None = None, memory_limit: str | None = None) -> Iterator:
    """A client of the scheduler at ``scheduler``, or of a local cluster of ``workers`` processes.

    Parameters
    ----------
    scheduler : str, optional
        The address of a running scheduler, e.g. ``tcp://host:8786``.
    workers : int, optional
        Without ``scheduler``: worker processes of a ``LocalCluster`` (one thread each).
    memory_limit : str, optional
        Each local worker's memory limit (``"2GB"``); beyond it the worker spills to disk.

    Yields
    ------
    distributed.Client

    Raises
    ------
    delcheck.errors.UsageError
        When dask is not installed, the memory limit cannot be read or the scheduler cannot be reached.
    """
    from . import require_dask

    require_dask()
    from dask.utils import parse_bytes
    from distributed import Client, LocalCluster

    if memory_limit is not None:
        try:
            parse_bytes(memory_limit)
        except (ValueError, TypeError):
            raise UsageError(f"--memory-limit {memory_limit!r} is not a size such as 2GB") from None
    if scheduler is not None:
        try:
            client = Client(scheduler, timeout="10s")
        except (OSError, TimeoutError) as e:
            raise UsageError(f"cannot reach the Dask scheduler at {scheduler}: {e}") from None
        with client:
            yield client
        return
    with (
        LocalCluster(
            n_workers=workers or 1,
            threads_per_worker=1,
            memory_limit=memory_limit or "auto",
            dashboard_address=None,
            # the scheduler's HTTP server (health, metrics) starts without the dashboard too: on a free
            # port, so a taken 8787 does not put a warning on stderr
            scheduler_kwargs={"dashboard_address": ":0"},
        ) as cluster,
        Client(cluster) as client,
    ):
        yield client
