"""examples/paper/make_figures.py regenerates the paper's figures, byte for byte the same each run."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
SCRIPT = ROOT / "examples" / "paper" / "make_figures.py"
NAMES = ["figure1.png", "figure2.png", "figure3.png", "figure4.png", "flagged.png"]


def _run(out: Path, **env) -> str:
    full = {**os.environ, "MPLBACKEND": "Agg", **env}
    full["PYTHONPATH"] = os.pathsep.join([str(ROOT / "src"), full.get("PYTHONPATH", "")])
    done = subprocess.run(
        [sys.executable, str(SCRIPT), "--out", str(out)], capture_output=True, text=True, env=full, timeout=300
    )
    assert done.returncode == 0, done.stderr
    return done.stdout


def test_figures_are_produced_and_reproducible(tmp_path):
    pytest.importorskip("matplotlib")
    pytest.importorskip("triangle")
    first = _run(tmp_path / "a")
    # A different SOURCE_DATE_EPOCH (matplotlib dates PDF and SVG by it, not PNG) changes nothing.
    second = _run(tmp_path / "b", SOURCE_DATE_EPOCH="0")
    assert first == second
    for name in NAMES:
        a = (tmp_path / "a" / name).read_bytes()
        b = (tmp_path / "b" / name).read_bytes()
        assert a[:8] == b"\x89PNG\r\n\x1a\n" and len(a) > 10_000
        assert a == b, f"{name} differs between two runs"
        assert b"Software" not in a and b"matplotlib" not in a
    # Figure 3's red edges are the reference's neighbour step on the same input.
    sys.path.insert(0, str(SCRIPT.parent))
    try:
        import make_figures
    finally:
        sys.path.remove(str(SCRIPT.parent))
    from test_paper import ref_neighbour_step

    pts, tris = make_figures.input_mesh()
    sp = int(first.split("S_p = ")[1].split(";")[0])
    removed, corrected = ref_neighbour_step(pts, tris, sp)
    assert corrected, "Figure 3 should have a corrected edge"
    assert f"neighbour step: removed {removed}, corrected {corrected}" in first
