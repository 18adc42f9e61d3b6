"""The peer of each delcheck workload: Shewchuk's Triangle, one process per run.

python benchmarks/peer.py verify POINTS.npy TRIANGLES.npy
    Triangle's own exact check of a given triangulation: it reads the
    mesh ('r'), and 'C' checks its consistency and that it is Delaunay
    with exact arithmetic.  Exit 0.

python benchmarks/peer.py rebuild POINTS.npy OUT.ply
    Triangle builds the Delaunay triangulation of the points from scratch,
    then the result is written as binary PLY with a numpy writer.  Exit 0.
"""

import sys

import numpy as np
import triangle
from meshfiles import write_ply


def main(argv):
    mode = argv[1]
    points = np.load(argv[2])
    if mode == "verify":
        triangles = np.load(argv[3])
        triangle.triangulate({"vertices": points[:, :2], "triangles": triangles}, "rCQ")
    elif mode == "rebuild":
        result = triangle.triangulate({"vertices": points[:, :2]}, "Q")
        write_ply(argv[3], result["vertices"], result["triangles"])
    else:
        raise SystemExit(f"unknown mode {mode!r}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
