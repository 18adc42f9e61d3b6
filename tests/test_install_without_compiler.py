"""An install with no working C compiler still works, on the numpy engine.

The package is built as ``pip install .`` builds it, but with ``CC=false``
(every compile fails), from a copy of the project; the wheel has no
extension, and the CLI run from it checks a mesh and names the numpy engine,
and repairs a mesh into its Delaunay triangulation (repair's Python kernels).
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import meshgen
import meshio
import numpy as np
import oracle
import pytest

ROOT = Path(__file__).resolve().parent.parent


def test_install_with_a_broken_compiler_runs_the_numpy_engine(tmp_path):
    pytest.importorskip("setuptools", minversion="77")  # the build without isolation uses this environment's
    project = tmp_path / "project"
    project.mkdir()
    for name in ("pyproject.toml", "setup.py", "README.md"):
        shutil.copy(ROOT / name, project / name)
    shutil.copytree(ROOT / "src", project / "src", ignore=shutil.ignore_patterns("*.so", "*.pyd", "__pycache__"))
    env = dict(os.environ, CC="false", CXX="false", LDSHARED="false")
    wheels = tmp_path / "wheels"
    build = subprocess.run(
        [
            sys.executable,
            "-m",
            "pip",
            "wheel",
            "--no-build-isolation",
            "--no-deps",
            "-q",
            "-w",
            str(wheels),
            str(project),
        ],
        env=env,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert build.returncode == 0, build.stderr
    (wheel,) = wheels.glob("delcheck-*.whl")
    with zipfile.ZipFile(wheel) as zf:
        names = zf.namelist()
        assert "delcheck/engine.py" in names and not any(n.endswith((".so", ".pyd")) for n in names)
        zf.extractall(tmp_path / "site")

    mesh = tmp_path / "square.vtk"
    meshio.write_points_cells(
        str(mesh),
        np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]),
        [("triangle", np.array([[0, 1, 2], [0, 2, 3]]))],
    )
    run_env = {k: v for k, v in os.environ.items() if k != "DELCHECK_ENGINE"}
    run_env["PYTHONPATH"] = str(tmp_path / "site")
    result = subprocess.run(
        [sys.executable, "-m", "delcheck", "verify", str(mesh), "--format", "json"],
        env=run_env,
        capture_output=True,
        text=True,
        timeout=120,
        cwd=tmp_path,
    )
    assert result.returncode == 0, result.stderr
    report = json.loads(result.stdout)
    assert report["engine"] == "numpy" and report["delaunay"] and report["cocircular_edges"] == 1
    where = subprocess.run(
        [sys.executable, "-c", "import delcheck; print(delcheck.__file__)"],
        env=run_env,
        capture_output=True,
        text=True,
        timeout=60,
        cwd=tmp_path,
    )
    assert where.stdout.strip().startswith(str(tmp_path / "site"))  # the wheel's package ran, not another
    # repair: a flipped mesh back to its Delaunay triangulation (no four points cocircular: the one there is)
    pts, tris = meshgen.random_delaunay(200, seed=3)
    bad = meshgen.write(tmp_path / "flipped.ply", pts, meshgen.perturbed(pts, tris, 30, seed=3), "ply")
    out = tmp_path / "repaired.ply"
    result = subprocess.run(
        [sys.executable, "-m", "delcheck", "repair", str(bad), str(out)],
        env=run_env,
        capture_output=True,
        text=True,
        timeout=300,
        cwd=tmp_path,
    )
    assert result.returncode == 0, result.stderr
    repaired = meshio.read(out)
    assert np.array_equal(repaired.points[:, :2], pts)
    got = repaired.cells_dict["triangle"]
    assert oracle.mesh_problems(pts, got) == []
    assert {tuple(sorted(t)) for t in got.tolist()} == {tuple(sorted(t)) for t in tris.tolist()}
