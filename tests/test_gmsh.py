"""Gmsh files with sparse node tags (finding ``gmsh-dense-node-tags``, docs/robustness.md).

meshio's Gmsh readers invert node tags through a dense array of max(tag) + 1 entries, so a
166-byte file with a node tag of 2**31 - 1 made ``delcheck verify`` fill 16 GB. ASCII Gmsh 2.2
and 4.1 files are now renumbered before meshio reads them (the same mesh); binary Gmsh 4.x
files with sparse tags are refused with one line.
"""

from __future__ import annotations

import json
import struct
import subprocess
import sys
import tempfile
import textwrap
import time
import warnings
from pathlib import Path

import meshgen
import meshio
import numpy as np
import pytest
from click.testing import CliRunner
from hypothesis import given, settings
from hypothesis import strategies as st

from delcheck.cli import main
from delcheck.errors import ReadError
from delcheck.formats import gmsh
from delcheck.io import read_mesh

ROOT = Path(__file__).resolve().parent.parent
FUZZ = ROOT / "tests" / "fixtures" / "fuzz"
SPARSE_ASCII = ["gmsh22_node_tag_2147483647.msh", "gmsh41_node_tag_2147483647.msh", "gmsh41_node_tag_268435455.msh"]
SPARSE_BINARY = "gmsh41_binary_node_tag_2147483647.msh"


def run(*args):
    result = CliRunner().invoke(main, [str(a) for a in args])
    return result.exit_code, result.stdout, result.stderr


def binary41(tags, points, triangles) -> bytes:
    """A binary Gmsh 4.1 file (meshio's layout): one node block, one triangle block."""
    n = len(tags)
    head = b"$MeshFormat\n4.1 1 8\n" + struct.pack("<i", 1) + b"\n$EndMeshFormat\n"
    nodes = (
        struct.pack("<4Q", 1, n, min(tags), max(tags))
        + struct.pack("<3i", 2, 1, 0)
        + struct.pack("<Q", n)
        + struct.pack(f"<{n}Q", *tags)
        + np.asarray(points, dtype="<f8").tobytes()
    )
    m = len(triangles)
    rows = np.column_stack([np.arange(1, m + 1), np.asarray(tags)[np.asarray(triangles)]]).astype("<u8")
    elements = struct.pack("<4Q", 1, m, 1, m) + struct.pack("<3i", 2, 1, 2) + struct.pack("<Q", m) + rows.tobytes()
    return head + b"$Nodes\n" + nodes + b"\n$EndNodes\n$Elements\n" + elements + b"\n$EndElements\n"


@pytest.mark.parametrize("name", SPARSE_ASCII)
def test_sparse_ascii_reproducers_read_as_the_mesh_they_are(name):
    t = time.process_time()
    data = read_mesh(FUZZ / name)
    assert time.process_time() - t < 1.0
    assert data.points.tolist() == [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]
    assert data.triangles.tolist() == [[0, 1, 2]]
    code, out, err = run("verify", "--format", "json", FUZZ / name)
    assert (code, err) == (0, "") and json.loads(out)["delaunay"]


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="RLIMIT_AS semantics")
def test_sparse_reproducers_under_a_2gb_address_space_limit():
    """Before the fix: exit 2, "Unable to allocate 16.0 GiB" (or, without a limit, 16 GB filled)."""
    script = textwrap.dedent("""
        import json, resource, sys
        resource.setrlimit(resource.RLIMIT_AS, (2 << 30, resource.getrlimit(resource.RLIMIT_AS)[1]))
        from click.testing import CliRunner
        from delcheck.cli import main
        out = [(CliRunner().invoke(main, ["verify", p]).exit_code) for p in sys.argv[1:]]
        # VmHWM, not ru_maxrss: Linux carries the parent's peak into ru_maxrss across
        # (v)fork + exec, so a large pytest process would count against this one.
        with open("/proc/self/status") as f:
            peak_kb = next(int(line.split()[1]) for line in f if line.startswith("VmHWM:"))
        print(json.dumps([out, peak_kb]))
    """)
    paths = [str(FUZZ / name) for name in SPARSE_ASCII + [SPARSE_BINARY]]
    proc = subprocess.run([sys.executable, "-c", script, *paths], capture_output=True, text=True, timeout=120, cwd=ROOT)
    codes, maxrss_kb = json.loads(proc.stdout.splitlines()[-1])
    assert codes == [0, 0, 0, 2] and maxrss_kb < 512 << 10


def test_sparse_binary_is_refused_with_one_line():
    path = FUZZ / SPARSE_BINARY
    with pytest.raises(
        ReadError,
        match=r"^Gmsh 4.1 binary file with sparse node tags \(largest 2147483647 for 3 "
        r"nodes\): not supported",
    ):
        read_mesh(path)
    for fmt in ([], ["--format", "json"]):
        code, out, err = run("verify", *fmt, path)
        assert code == 2 and err.count("\n") == 1
        assert err.startswith(f"delcheck: {path}: Gmsh 4.1 binary file with sparse node tags")
    assert json.loads(out)["exit_code"] == 2


def test_dense_binary_is_read_directly(tmp_path):
    path = tmp_path / "dense.msh"
    path.write_bytes(binary41([1, 2, 3], [[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 1, 2]]))
    with gmsh.readable(path) as source:
        assert source == path  # no copy
    assert read_mesh(path).triangles.tolist() == [[0, 1, 2]]


def test_normal_files_are_not_copied(tmp_path):
    pts, tris = meshgen.random_delaunay(50, 3)
    pts = np.column_stack([pts, np.zeros(len(pts))])
    for fmt, binary in (("gmsh22", False), ("gmsh22", True), ("gmsh", False), ("gmsh", True)):
        path = tmp_path / f"{fmt}{int(binary)}.msh"
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            meshio.write(path, meshio.Mesh(pts, [("triangle", tris)]), file_format=fmt, binary=binary)
        with gmsh.readable(path) as source:
            assert source == path
        assert np.array_equal(read_mesh(path).triangles, tris)


@settings(max_examples=30, deadline=None)
@given(
    n=st.integers(3, 40),
    seed=st.integers(0, 2**16),
    version=st.sampled_from(["gmsh22", "gmsh"]),
    big=st.sampled_from([2**21, 2**28 - 1, 2**31 - 1, 2**40, 2**53]),
)
def test_renumbered_ascii_files_read_as_their_dense_twins(tmp_path_factory, n, seed, version, big):
    """Sparse tags (shuffled, one of them huge) read exactly as the same file with tags 1..n."""
    if version == "gmsh22" and big > 2**31 - 1:
        big = 2**31 - 1  # Gmsh 2.2 tags are C ints
    pts, tris = meshgen.random_delaunay(n, seed)
    pts = np.column_stack([pts, np.zeros(n)])
    rng = np.random.default_rng(seed)
    tags = rng.choice(np.arange(1, 10 * n + 1), size=n, replace=False)
    tags[rng.integers(n)] = big
    d = tmp_path_factory.mktemp("sparse")
    dense = d / "dense.msh"
    cell_data = {
        "gmsh:physical": [np.full(len(tris), 7, dtype=np.int32)],
        "gmsh:geometrical": [np.ones(len(tris), dtype=np.int32)],
    }
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        meshio.write(
            dense, meshio.Mesh(pts, [("triangle", tris)], cell_data=cell_data), file_format=version, binary=False
        )
    text = dense.read_text()
    sparse = d / "sparse.msh"
    sparse.write_text(_retag(text, version, tags))
    want, got = read_mesh(dense), read_mesh(sparse)
    assert np.array_equal(got.points, want.points) and np.array_equal(got.triangles, want.triangles)
    assert sorted(got.triangle_data) == sorted(want.triangle_data)
    for key in want.triangle_data:
        assert np.array_equal(got.triangle_data[key], want.triangle_data[key])
    assert not list(Path(tempfile.gettempdir()).glob("delcheck-gmsh-*"))  # the copy is gone


def _retag(text: str, version: str, tags) -> str:
    """``text`` with node tag k + 1 replaced by tags[k] in $Nodes and $Elements."""
    head, rest = text.split("$Nodes\n", 1)
    nodes, rest = rest.split("$EndNodes\n", 1)
    middle, rest = rest.split("$Elements\n", 1)
    elements, tail = rest.split("$EndElements\n", 1)
    new = {k + 1: int(t) for k, t in enumerate(tags)}
    lines = nodes.splitlines()
    if version == "gmsh22":
        lines[1:] = [" ".join([str(new[int(w[0])])] + w[1:]) for w in (line.split() for line in lines[1:])]
        elines = elements.splitlines()
        out = [elines[0]]
        for line in elines[1:]:
            w = line.split()
            out.append(" ".join(w[:-3] + [str(new[int(v)]) for v in w[-3:]]))
    else:
        i, out_nodes = 1, [lines[0]]
        while i < len(lines):
            block = lines[i].split()
            k = int(block[3])
            out_nodes.append(lines[i])
            out_nodes += [str(new[int(t)]) for t in lines[i + 1 : i + 1 + k]]
            out_nodes += lines[i + 1 + k : i + 1 + 2 * k]
            i += 1 + 2 * k
        lines = out_nodes
        elines = elements.splitlines()
        out, i = [elines[0]], 1
        while i < len(elines):
            block = elines[i].split()
            k = int(block[3])
            out.append(elines[i])
            for line in elines[i + 1 : i + 1 + k]:
                w = line.split()
                out.append(" ".join([w[0]] + [str(new[int(v)]) for v in w[1:]]))
            i += 1 + k
    return (
        head
        + "$Nodes\n"
        + "\n".join(lines)
        + "\n$EndNodes\n"
        + middle
        + "$Elements\n"
        + "\n".join(out)
        + "\n$EndElements\n"
        + tail
    )


def test_sparse_tags_below_1_are_refused_not_repaired(tmp_path):
    path = tmp_path / "neg.msh"
    path.write_text(
        "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$Nodes\n3\n-4 0 0 0\n2 1 0 0\n2147483647 0 1 0\n$EndNodes\n"
        "$Elements\n1\n1 2 2 0 1 -4 2 2147483647\n$EndElements\n"
    )
    code, _, err = run("verify", path)
    assert code == 2 and err == (
        f"delcheck: {path}: Gmsh 2.2 ASCII file with sparse node tags (largest 2147483647 "
        "for 3 nodes): tags below 1 too\n"
    )


@pytest.mark.parametrize("binary", [False, True])
def test_a_nodes_header_declaring_more_nodes_than_its_blocks_is_refused(tmp_path, binary):
    """meshio allocates the declared count with np.empty and reads the unfilled rows (garbage) as
    tags and points: a 4.1 file declaring 777 nodes with 3 in its block made it ask for terabytes."""
    path = tmp_path / "count.msh"
    if binary:
        data = bytearray(binary41([1, 2, 3], [[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 1, 2]]))
        at = data.index(b"$Nodes\n") + 7 + 8
        data[at : at + 8] = struct.pack("<Q", 777)
        path.write_bytes(bytes(data))
    else:
        path.write_text(
            "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n$Nodes\n1 777 1 3\n2 1 0 3\n1\n2\n3\n0 0 0\n1 0 0\n"
            "0 1 0\n$EndNodes\n$Elements\n1 1 1 1\n2 1 2 1\n1 1 2 3\n$EndElements\n"
        )
    code, _, err = run("verify", path)
    assert code == 2 and err == f"delcheck: {path}: Gmsh 4.1 $Nodes section declares 777 nodes, its blocks hold 3\n"
