"""The engine policy: the engine is named in every report, and the results never depend on it or on the threads."""

from __future__ import annotations

import json

import engines
import meshgen
import oracle
import pytest
from click.testing import CliRunner

from delcheck import engine, verify
from delcheck.cli import main

try:
    from delcheck import _core  # noqa: F401 - only whether it is built
except ImportError:
    BUILT = False
else:
    BUILT = True


def test_the_build_made_the_extension_when_ci_asks_for_it(monkeypatch):
    """Where the compiled engine is expected (tests/engines.py; .ci/run says so), the build must have made it."""
    if engines.EXPECTED != "compiled":
        pytest.skip("DELCHECK_EXPECT_ENGINE=numpy: the numpy engine is expected")
    monkeypatch.delenv("DELCHECK_ENGINE", raising=False)
    assert BUILT and engine.engine() == "compiled"


def test_numpy_is_forced_by_the_environment(monkeypatch):
    monkeypatch.setenv("DELCHECK_ENGINE", "numpy")
    assert engine.engine() == "numpy" and engine.core() is None and engine.fast_kernels(10**9) is None
    monkeypatch.delenv("DELCHECK_ENGINE")
    assert engine.engine() == ("compiled" if BUILT else "numpy")


def test_threads_from_the_environment(monkeypatch):
    monkeypatch.setenv("DELCHECK_THREADS", "3")
    assert engine.threads() == 3
    monkeypatch.setenv("DELCHECK_THREADS", "0")
    assert engine.threads() == 1
    monkeypatch.setenv("DELCHECK_THREADS", "none")
    assert engine.threads() in (1, 2)


@pytest.mark.parametrize("forced", ["numpy", ""])
def test_reports_name_the_engine(monkeypatch, tmp_path, square, forced):
    import meshio

    monkeypatch.setenv("DELCHECK_ENGINE", forced)
    expected = "numpy" if forced == "numpy" or not BUILT else "compiled"
    pts, tris = square
    assert verify(pts, tris).to_dict()["engine"] == expected
    path = tmp_path / "sq.vtk"
    meshio.write_points_cells(str(path), pts, [("triangle", tris)])
    runner = CliRunner()
    result = runner.invoke(main, ["verify", str(path), "--format", "json"], catch_exceptions=False)
    assert result.exit_code == 0
    assert json.loads(result.output)["engine"] == expected
    result = runner.invoke(main, ["verify", str(path)], catch_exceptions=False)
    assert f"engine: {expected}" in result.output
    for fmt in ("json", "text"):
        result = runner.invoke(main, ["repair", "--dry-run", str(path), "--format", fmt], catch_exceptions=False)
        assert result.exit_code == 0
        if fmt == "json":
            assert json.loads(result.output)["engine"] == expected
        else:
            assert f"engine: {expected}" in result.output


def _cases():
    pts, tris = meshgen.random_delaunay(400, seed=12)
    yield "random", pts, tris
    yield "flipped", pts, meshgen.perturbed(pts, tris, 60, seed=12)
    gpts, gtris = meshgen.grid(15, 15, 0.1, seed=3)
    yield "cocircular grid", gpts, gtris
    yield "tiny", pts * 2.0**-1040, tris
    clockwise = tris.copy()
    clockwise[::7, [1, 2]] = clockwise[::7, [2, 1]]
    yield "some clockwise", pts, clockwise
    folded = tris.copy()
    folded[3] = folded[4]
    yield "a repeated triangle", pts, folded


def _comparable(report) -> dict:
    out = report.to_dict()
    del out["seconds"], out["engine"]
    return out


@pytest.mark.parametrize("name, pts, tris", list(_cases()), ids=lambda v: v if isinstance(v, str) else "")
def test_results_identical_whatever_the_engine_and_threads(monkeypatch, name, pts, tris):
    monkeypatch.setenv("DELCHECK_ENGINE", "numpy")
    reference = _comparable(verify(pts, tris))
    monkeypatch.delenv("DELCHECK_ENGINE")
    for k in ("1", "2", "3"):
        monkeypatch.setenv("DELCHECK_THREADS", k)
        assert _comparable(verify(pts, tris)) == reference, (name, k)
    if name in ("random", "flipped", "cocircular grid"):  # and both are the oracle's answer
        edges = sorted(tuple(e["edge"]) for e in reference["non_delaunay_edges"])
        assert edges == [e for e, _ in oracle.non_delaunay_edges(pts, tris)]
