"""Exceptions raised by the library, and the exit codes the CLI maps them to.

The library never prints and never exits: it raises one of these, and
:mod:`delcheck.cli` turns it into one line on stderr and a documented exit code.
The exit codes are defined here and nowhere else:

====  =====================  ==================================================
code  constant               meaning
====  =====================  ==================================================
0     :data:`EXIT_CLEAN`      every file checked is Delaunay (or repaired)
1     :data:`EXIT_FINDINGS`   some file is not Delaunay, or failed a gate
2     :data:`EXIT_USAGE`      bad call or option, unreadable or unwritable file, a failed cluster
3     :data:`EXIT_INVALID`    a readable mesh that is not a valid triangulation
4     :data:`EXIT_INTERNAL`   a bug in delcheck (a self-check failed)
130   :data:`EXIT_INTERRUPTED` Ctrl-C or SIGTERM
====  =====================  ==================================================
"""

from __future__ import annotations

__all__ = [
    "EXIT_CLEAN",
    "EXIT_FINDINGS",
    "EXIT_USAGE",
    "EXIT_INVALID",
    "EXIT_INTERNAL",
    "EXIT_INTERRUPTED",
    "DelcheckError",
    "UsageError",
    "ReadError",
    "WriteError",
    "ClusterError",
    "InvalidMeshError",
    "InternalError",
]

EXIT_CLEAN = 0
EXIT_FINDINGS = 1
EXIT_USAGE = 2
EXIT_INVALID = 3
EXIT_INTERNAL = 4
EXIT_INTERRUPTED = 130


class DelcheckError(Exception):
    """Base class of every error delcheck raises on purpose."""

    exit_code = EXIT_INTERNAL


class UsageError(DelcheckError, ValueError):
    """The call itself is wrong: a badly shaped array, a bad option value, an unknown format, an unsafe output path.

    A :class:`ValueError` too, so callers that catch ``ValueError`` around a
    library call keep working.
    """

    exit_code = EXIT_USAGE


class ReadError(DelcheckError):
    """A file that cannot be read as a mesh (missing, unknown format, corrupt)."""

    exit_code = EXIT_USAGE


class WriteError(DelcheckError):
    """A mesh that cannot be written (bad directory, unsupported format, no permission)."""

    exit_code = EXIT_USAGE


class ClusterError(DelcheckError):
    """A Dask cluster that could not finish a distributed run (a worker lost, the scheduler gone)."""

    exit_code = EXIT_USAGE


class InvalidMeshError(DelcheckError):
    """A readable mesh that is not a valid triangulation, raised where a verdict needs one."""

    exit_code = EXIT_INVALID


class InternalError(DelcheckError):
    """A self-check failed: a bug in delcheck, never a silently wrong answer."""

    exit_code = EXIT_INTERNAL
