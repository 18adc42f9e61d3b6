"""Exceptions raised by the library; the CLI maps each to an exit code.

The library never prints and never exits: it raises one of these, and
:mod:`delcheck.cli` turns it into one line on stderr and a documented exit code.
"""

from __future__ import annotations


class DelcheckError(Exception):
    """Base class of every error delcheck raises on purpose."""

    exit_code = 4


class UsageError(DelcheckError):
    """The call itself is wrong (bad option value, unknown format, unsafe output path)."""

    exit_code = 2


class ReadError(DelcheckError):
    """A file that cannot be read as a mesh (missing, unknown format, corrupt)."""

    exit_code = 2


class WriteError(DelcheckError):
    """A mesh that cannot be written (bad directory, unsupported format, no permission)."""

    exit_code = 2


class InvalidMeshError(DelcheckError):
    """A readable mesh that is not a valid triangulation, raised where a verdict needs one."""

    exit_code = 3


class InternalError(DelcheckError):
    """A self-check failed: a bug in delcheck, never a silently wrong answer."""

    exit_code = 4
