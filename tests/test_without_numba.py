"""numba is optional (the ``numba`` extra): the C extension has every kernel, and without both, repair says so.

Each test runs delcheck in a child process in which ``import numba`` fails,
as in an install without the extra.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import engines
import meshgen
import meshio
import numpy as np
import oracle
import pytest

import delcheck

# The delcheck these tests import (installed, with its extension, or the source tree): the child runs the same one.
HOME = Path(delcheck.__file__).resolve().parent.parent
NO_NUMBA = "import sys; sys.modules['numba'] = None; from delcheck.cli import entry; sys.argv[0] = 'delcheck'; entry()"


def run(*args, engine=None):
    env = {**os.environ, "PYTHONPATH": str(HOME) + os.pathsep + os.environ.get("PYTHONPATH", "")}
    env.pop("DELCHECK_ENGINE", None)
    if engine:
        env["DELCHECK_ENGINE"] = engine
    done = subprocess.run([sys.executable, "-c", NO_NUMBA, *map(str, args)], env=env, capture_output=True, text=True)
    return done.returncode, done.stdout, done.stderr


@pytest.fixture
def flipped(tmp_path):
    pts, tris = meshgen.random_delaunay(40, seed=5)
    bad = meshgen.perturbed(pts, tris, 6, seed=5)
    assert oracle.non_delaunay_edges(pts, bad)  # not Delaunay: the repair has work to do
    return pts, bad, meshgen.write(tmp_path / "in.ply", pts, bad, "ply")


def test_compiled_engine_repairs_without_numba(tmp_path, flipped):
    engines.compiled_module("delcheck._core")
    pts, _, path = flipped
    out = tmp_path / "out.ply"
    code, _, err = run("repair", path, out)
    assert code == 0, err
    result = meshio.read(out)
    assert np.array_equal(result.points[:, :2], pts)
    assert oracle.non_delaunay_edges(pts, result.cells_dict["triangle"]) == []


def test_numpy_engine_without_numba_refuses_repair_in_one_line_and_still_verifies(tmp_path, flipped):
    pts, bad, path = flipped
    out = tmp_path / "out.ply"
    code, stdout, stderr = run("repair", path, out, engine="numpy")
    assert code == 2 and stdout == "" and not out.exists()
    assert len(stderr.strip().splitlines()) == 1 and "pip install 'delcheck[numba]'" in stderr, stderr
    assert not list(tmp_path.glob("*.tmp*")) and sorted(p.name for p in tmp_path.iterdir()) == ["in.ply"]
    code, stdout, stderr = run("verify", "--format", "json", path, engine="numpy")
    assert code == 1, stderr
    doc = json.loads(stdout)
    assert doc["engine"] == "numpy"
    assert [(tuple(r["edge"]), tuple(r["opposite"])) for r in doc["non_delaunay_edges"]] == oracle.non_delaunay_edges(
        pts, bad
    )
