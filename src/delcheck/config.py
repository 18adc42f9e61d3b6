"""Settings from ``[tool.delcheck]`` in ``pyproject.toml`` or from ``delcheck.toml``.

The file is found from the working directory upwards: in each directory a
``delcheck.toml`` first, then a ``pyproject.toml`` that has a
``[tool.delcheck]`` table (one without it is passed over). ``--config PATH``
names the file instead and ``--isolated`` ignores every file. Command-line
flags override the file; per-file tables override the file's top level, in
the order written.

Keys (``delcheck.toml`` has them at its top level)::

    constrained = false            # the defaults of the verify options
    conforming = false
    merge-duplicates = false
    tolerance = 1e-6               # degrees, >= 0
    min-angle = 20                 # quality gate, degrees in (0, 60]
    max-radius-edge-ratio = 1.5    # quality gate, > 0.5
    ignore = ["reoriented_triangles"]  # finding codes left out of the report
    select = ["unused_points"]     # only these finding codes are reported

    [tool.delcheck.per-file."domains/*.msh"]   # [per-file."..."] in delcheck.toml
    constrained = true

A glob is matched (``fnmatch``: ``*`` also crosses ``/``) against the file's
path relative to the config file's directory, or against the path as given
when the file lies outside it. ``ignore`` and ``select`` only choose which
findings are reported: verdicts and exit codes never change.

An unknown key or a bad value raises :class:`ConfigError` (exit 2) naming
the file and the key.
"""

from __future__ import annotations

import fnmatch
import os
import sys
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from .errors import UsageError

if sys.version_info >= (3, 11):
    import tomllib
else:  # Python 3.10 has no tomllib; tomli is the same parser (a dependency there only)
    import tomli as tomllib

__all__ = ["Config", "ConfigError", "find_config", "load_config", "KEYS", "filter_findings"]


class ConfigError(UsageError):
    """A configuration file that cannot be read, or has an unknown key or a bad value (exit 2)."""


def _bool(value):
    if not isinstance(value, bool):
        raise ValueError("must be true or false")
    return value


def _number(low: float, high: float | None = None, *, low_open: bool = False):
    def check(value):
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ValueError("must be a number")
        value = float(value)
        ok = (value > low if low_open else value >= low) and (high is None or value <= high)
        if not ok or value != value:
            bounds = f"{'>' if low_open else '>='} {low:g}" + ("" if high is None else f" and <= {high:g}")
            raise ValueError(f"must be a number {bounds}")
        return value

    return check


def _codes(value):
    from .findings import FINDING_CODES

    if not isinstance(value, list) or not all(isinstance(v, str) for v in value):
        raise ValueError("must be a list of finding codes")
    unknown = [v for v in value if v not in FINDING_CODES]
    if unknown:
        raise ValueError(f"unknown finding code {unknown[0]!r} (known: {', '.join(sorted(FINDING_CODES))})")
    return tuple(value)


# Key -> validator. The names are the command-line options'.
KEYS = {
    "constrained": _bool,
    "conforming": _bool,
    "merge-duplicates": _bool,
    "tolerance": _number(0.0),
    "min-angle": _number(0.0, 60.0, low_open=True),
    "max-radius-edge-ratio": _number(0.5, low_open=True),
    "ignore": _codes,
    "select": _codes,
}


@dataclass
class Config:
    """A parsed configuration file.

    Attributes
    ----------
    path : pathlib.Path or None
        The file (None: no file, every default).
    settings : dict
        The top-level keys, validated.
    per_file : list of (str, dict)
        Globs and their keys, in the file's order.
    """

    path: Path | None = None
    settings: dict[str, Any] = field(default_factory=dict)
    per_file: list[tuple[str, dict[str, Any]]] = field(default_factory=list)

    def for_file(self, file) -> dict[str, Any]:
        """The settings for one input file: the top level, then every per-file table whose glob matches."""
        merged = dict(self.settings)
        if not self.per_file:
            return merged
        name = Path(str(file))
        try:
            base = self.path.parent if self.path is not None else Path(".")  # globs: relative to the file's directory
            relative = Path(os.path.relpath(name.resolve(), base.resolve()))
            if relative.parts[:1] == ("..",):
                relative = name
        except ValueError:  # another drive (Windows)
            relative = name
        candidates = {relative.as_posix(), name.as_posix(), str(file)}  # str: a URL as given (Path folds its //)
        for pattern, keys in self.per_file:
            if any(fnmatch.fnmatchcase(c, pattern) for c in candidates):
                merged.update(keys)
        return merged


def _validated(table: dict, where: str, path: Path, *, allow_per_file: bool) -> dict[str, Any]:
    out = {}
    for key, value in table.items():
        if key == "per-file" and allow_per_file:
            continue
        if key not in KEYS:
            raise ConfigError(
                f"{path}: {where} unknown key {key!r} (known: {', '.join(KEYS)}"
                + (", per-file)" if allow_per_file else ")")
            )
        try:
            out[key] = KEYS[key](value)
        except ValueError as exc:
            raise ConfigError(f"{path}: {where} key {key!r}: {exc}") from None
    return out


def load_config(path) -> Config:
    """Read and validate one configuration file.

    Parameters
    ----------
    path : str or os.PathLike
        A ``pyproject.toml`` (its ``[tool.delcheck]`` table; none is no
        settings) or any other TOML file (its top level, as ``delcheck.toml``).

    Returns
    -------
    Config

    Raises
    ------
    ConfigError
        Unreadable or invalid TOML, an unknown key or a bad value.
    """
    path = Path(path)
    try:
        with open(path, "rb") as handle:
            document = tomllib.load(handle)
    except OSError as exc:
        raise ConfigError(f"{path}: cannot read the configuration file: {exc.strerror or exc}") from None
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"{path}: not valid TOML: {exc}") from None
    if path.name == "pyproject.toml":
        table, where = document.get("tool", {}).get("delcheck", {}), "[tool.delcheck]"
    else:
        table, where = document, "top level"
    if not isinstance(table, dict):
        raise ConfigError(f"{path}: {where} must be a table")
    config = Config(path=path, settings=_validated(table, where, path, allow_per_file=True))
    per_file = table.get("per-file", {})
    prefix = "[tool.delcheck.per-file" if where.startswith("[") else "[per-file"
    if not isinstance(per_file, dict) or not all(isinstance(v, dict) for v in per_file.values()):
        raise ConfigError(f"{path}: {where} key 'per-file': must be a table of tables, one per glob")
    for pattern, keys in per_file.items():
        config.per_file.append((pattern, _validated(keys, f'{prefix}."{pattern}"]', path, allow_per_file=False)))
    return config


def find_config(start=None) -> Path | None:
    """The configuration file that applies in ``start`` (default: the working directory), or None.

    From ``start`` upwards: ``delcheck.toml``, else a ``pyproject.toml`` with
    a ``[tool.delcheck]`` table.
    """
    directory = Path(start if start is not None else os.getcwd()).resolve()
    for folder in (directory, *directory.parents):
        candidate = folder / "delcheck.toml"
        if candidate.is_file():
            return candidate
        candidate = folder / "pyproject.toml"
        if candidate.is_file() and _has_delcheck_table(candidate):
            return candidate
    return None


def _has_delcheck_table(pyproject: Path) -> bool:
    try:
        with open(pyproject, "rb") as handle:
            return "delcheck" in tomllib.load(handle).get("tool", {})
    except OSError:
        return False
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"{pyproject}: not valid TOML: {exc}") from None


def filter_findings(report, *, select=None, ignore=()) -> None:
    """Keep only the findings ``select`` names (all when None) and drop those ``ignore`` names.

    Only what is reported changes: ``report.valid`` and ``report.delaunay``,
    hence the exit code, stay as the checks decided.
    """
    report.findings = [f for f in report.findings if (select is None or f.code in select) and f.code not in ignore]
