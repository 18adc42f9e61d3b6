"""The disk size of delcheck and its required dependencies, as `pip install .` puts them.

Usage:

    python benchmarks/install_size.py

Makes a fresh virtual environment, records the size of its site-packages,
runs ``pip install`` of this checkout (no extras: what every user installs,
the C extension included), and reports what that added, in total and per
installed distribution (from each distribution's RECORD). Needs the package
index; takes about a minute.
"""

from __future__ import annotations

import json
import subprocess
import sys
import sysconfig
import tempfile
import venv
from importlib import metadata
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
GOAL_MB = 100  # issue 12


def _tree_bytes(path: Path) -> int:
    return sum(p.stat().st_size for p in path.rglob("*") if p.is_file() and not p.is_symlink())


def _site_packages(env: Path) -> Path:
    return Path(sysconfig.get_path("purelib", vars={"base": str(env), "platbase": str(env)}))


def measure() -> dict:
    """Install this checkout into a fresh environment; the megabytes it added, in total and by distribution."""
    with tempfile.TemporaryDirectory() as tmp:
        env = Path(tmp) / "venv"
        venv.create(env, with_pip=True)
        site = _site_packages(env)
        before = {d.metadata["Name"].lower() for d in metadata.distributions(path=[str(site)])}
        empty = _tree_bytes(site)
        python = env / "bin" / "python"
        subprocess.run(
            [str(python), "-m", "pip", "install", "-q", "--no-cache-dir", str(ROOT)],
            check=True,
            stdout=subprocess.DEVNULL,
        )
        total = _tree_bytes(site) - empty
        added = {}
        for dist in metadata.distributions(path=[str(site)]):
            name = dist.metadata["Name"].lower()
            if name in before:
                continue
            files = [site / f for f in (dist.files or [])]
            added[name] = sum(f.stat().st_size for f in files if f.is_file())
    return {"total_mb": total / 1e6, "by_distribution_mb": {k: v / 1e6 for k, v in sorted(added.items())}}


def main() -> int:
    result = measure()
    print(json.dumps(result, indent=1))
    ok = result["total_mb"] <= GOAL_MB
    print(
        f"install size {result['total_mb']:.0f} MB (goal <= {GOAL_MB} MB): {'met' if ok else 'NOT met'}",
        file=sys.stderr,
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
