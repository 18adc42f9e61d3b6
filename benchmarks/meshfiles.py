"""Small, fast mesh writers for the benchmark (numpy only, no meshio).

Both the case generator and the peer script use them, so the peer writes its
output in the same speed class as a numpy-based binary PLY writer.

* Binary PLY: ``format binary_little_endian 1.0``, vertices ``double x, y, z``
  (z = 0 for 2D points), faces ``list uchar int vertex_indices`` -- the layout
  meshio itself writes.
* OBJ: ``v x y 0`` lines with the shortest repr that round-trips each double
  exactly, then ``f i j k`` lines (1-based).
"""

from __future__ import annotations

import os

import numpy as np


def _xyz(points: np.ndarray) -> np.ndarray:
    points = np.asarray(points, dtype=np.float64)
    if points.shape[1] == 3:
        return np.ascontiguousarray(points)
    out = np.zeros((len(points), 3), dtype=np.float64)
    out[:, :2] = points
    return out


def write_ply(path, points: np.ndarray, triangles: np.ndarray) -> None:
    """Binary little-endian PLY, written atomically (temp file + rename)."""
    xyz = _xyz(points)
    triangles = np.asarray(triangles)
    face = np.empty(len(triangles), dtype=np.dtype([("n", "u1"), ("v", "<i4", (3,))]))  # packed, 13 bytes
    face["n"] = 3
    face["v"] = triangles
    header = (
        "ply\nformat binary_little_endian 1.0\ncomment written by delcheck benchmarks\n"
        f"element vertex {len(xyz)}\nproperty double x\nproperty double y\nproperty double z\n"
        f"element face {len(face)}\nproperty list uchar int vertex_indices\nend_header\n"
    )
    tmp = f"{path}.tmp{os.getpid()}"
    with open(tmp, "wb") as f:
        f.write(header.encode("ascii"))
        xyz.astype("<f8", copy=False).tofile(f)
        face.tofile(f)
    os.replace(tmp, path)


def write_obj(path, points: np.ndarray, triangles: np.ndarray, chunk: int = 1 << 18) -> None:
    """Text OBJ with exactly round-tripping coordinates (Python's float repr)."""
    points = np.asarray(points, dtype=np.float64)[:, :2]
    triangles = np.asarray(triangles, dtype=np.int64) + 1
    tmp = f"{path}.tmp{os.getpid()}"
    with open(tmp, "w", encoding="ascii", newline="\n") as f:
        f.write("# written by delcheck benchmarks\n")
        for s in range(0, len(points), chunk):
            block = points[s : s + chunk]
            f.write(("v %r %r 0\n" * len(block)) % tuple(block.ravel().tolist()))
        for s in range(0, len(triangles), chunk):
            block = triangles[s : s + chunk]
            f.write(("f %d %d %d\n" * len(block)) % tuple(block.ravel().tolist()))
    os.replace(tmp, path)
