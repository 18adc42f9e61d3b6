"""Repair on the numpy engine, with no C extension: its Python kernels give the compiled engine's result.

Each test runs ``delcheck repair`` in a child process in which the extension
``delcheck._core`` cannot be imported and ``DELCHECK_ENGINE=numpy`` is set,
as in an install without a C compiler, and judges the output by the Fraction
oracle or scipy, then compares it with the compiled engine's output (when the
extension is built): the same triangles, in the same slots and vertex order
where delcheck.repair takes the same path on both engines.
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

import delcheck

# The delcheck these tests import (installed, with its extension, or the source tree): the child runs the same one.
HOME = Path(delcheck.__file__).resolve().parent.parent
NO_EXTENSION = "import sys; sys.modules['delcheck._core'] = None; from delcheck.cli import entry; sys.argv[0] = 'delcheck'; entry()"
COMPILED = "from delcheck.cli import entry; import sys; sys.argv[0] = 'delcheck'; entry()"


def run(*args, numpy_engine=True):
    env = {**os.environ, "PYTHONPATH": str(HOME) + os.pathsep + os.environ.get("PYTHONPATH", "")}
    env.pop("DELCHECK_ENGINE", None)
    if numpy_engine:
        env["DELCHECK_ENGINE"] = "numpy"
    script = NO_EXTENSION if numpy_engine else COMPILED
    done = subprocess.run([sys.executable, "-c", script, *map(str, args)], env=env, capture_output=True, text=True)
    return done.returncode, done.stdout, done.stderr


def repaired(tmp_path, pts, tris, name):
    """The numpy engine's repair of the mesh and its JSON report; and the compiled engine's triangles."""
    src = meshgen.write(tmp_path / f"{name}.ply", pts, tris, "ply")
    out = tmp_path / f"{name}_numpy.ply"
    code, stdout, stderr = run("repair", "--format", "json", src, out)
    assert code == 0, stderr
    doc = json.loads(stdout)
    result = meshio.read(out)
    assert np.array_equal(result.points[:, :2], pts)
    tri = result.cells_dict["triangle"]
    engines.compiled_module("delcheck._core")
    out_c = tmp_path / f"{name}_compiled.ply"
    code, _, stderr = run("repair", src, out_c, numpy_engine=False)
    assert code == 0, stderr
    return tri, doc, meshio.read(out_c).cells_dict["triangle"]


def test_flipped_random_mesh(tmp_path):
    pts, tris = meshgen.random_delaunay(300, seed=5)
    bad = meshgen.perturbed(pts, tris, 40, seed=5)
    assert oracle.non_delaunay_edges(pts, bad)  # not Delaunay: the repair has work to do
    tri, doc, compiled = repaired(tmp_path, pts, bad, "flipped")
    assert doc["engine"] == "numpy"
    assert oracle.mesh_problems(pts, tri) == [] and oracle.non_delaunay_edges(pts, tri) == []
    assert np.array_equal(tri, compiled)


def test_flipped_cocircular_grid(tmp_path):
    """Degenerate: every grid square is cocircular, so which diagonal each keeps is the kernels' tie rule."""
    pts, tris = meshgen.grid(14, 11, seed=2)
    bad = meshgen.perturbed(pts, tris, 40, seed=2)
    assert oracle.non_delaunay_edges(pts, bad)
    tri, doc, compiled = repaired(tmp_path, pts, bad, "grid")
    assert oracle.mesh_problems(pts, tri) == [] and oracle.is_delaunay(pts, tri)
    assert oracle.area2(pts, tri) == oracle.hull_area2(pts)
    assert np.array_equal(tri, compiled)


def test_sweep_triangulation_is_rebuilt_into_scipy_s(tmp_path):
    """Far from Delaunay (an x-sorted sweep): thousands of flips give the unique Delaunay triangulation."""
    pts = meshgen.random_points(1500, 3)
    sweep = meshgen.sweep_triangulation(pts)
    tri, _, compiled = repaired(tmp_path, pts, sweep, "sweep")
    assert {tuple(sorted(t)) for t in tri.tolist()} == {tuple(sorted(t)) for t in meshgen.scipy_delaunay(pts).tolist()}
    assert oracle.mesh_problems(pts, tri) == []
    # The same triangles as the compiled engine's; not in the same slots: on the numpy engine
    # delcheck.repair queues the flips from other signs than the compiled check's (not the kernels).
    assert {tuple(sorted(t)) for t in tri.tolist()} == {tuple(sorted(t)) for t in compiled.tolist()}
