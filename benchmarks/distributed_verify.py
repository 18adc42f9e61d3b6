"""Benchmark of ``delcheck verify --scheduler``: wall time and peak memory on a real Dask cluster.

(Not named distributed.py: run as a script, it would shadow the distributed package.)

For each size it writes (once, cached) a binary PLY of a jittered grid
triangulated cell by cell with the exact in-circle test (so the mesh is
Delaunay up to the odd cell; its boundary lies on the square's sides). Then:

* the in-memory ``delcheck verify FILE`` (at the sizes given by --in-memory),
* ``delcheck verify --scheduler ADDRESS FILE`` against a ``dask scheduler`` and
  W ``dask worker`` processes (``--nthreads 1 --memory-limit``), for each W
  of --workers,

each run once as a subprocess. It reports the wall time, the client's peak
RSS (``wait4``) and each worker's peak RSS (worker process and its children,
sampled every 0.1 s with psutil), and checks that the distributed JSON
report equals the in-memory one where both ran. Results go to stdout as a
Markdown table and to ``--json``.

With ``--partitions POINTS TRIANGLES`` the first size also runs on 2 workers
through the Python API with that many rows per partition: many partitions,
so it shows what the number of tasks costs.

    python benchmarks/distributed_verify.py --sizes 10000000 50000000 --in-memory 10000000 --workers 1 2 \
        --big-workers 2 --memory-limit 2GB --partitions 100000 200000 --shuffled

``--shuffled`` also runs the first size with its triangles in random order
(the worst case: almost every half-edge leaves its partition).
"""

from __future__ import annotations

import argparse
import json
import os
import socket
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent


def log(msg: str) -> None:
    print(f"[distributed] {msg}", file=sys.stderr, flush=True)


def _rows_xy(k: int, j0: int, j1: int, seed: int, jitter: float) -> np.ndarray:
    """Coordinates of grid rows ``j0:j1`` (each row's jitter from its own seed, so any rows can be remade)."""
    out = np.empty((j1 - j0, k, 2))
    x = np.arange(k, dtype=np.float64)
    for r, j in enumerate(range(j0, j1)):
        dx, dy = np.random.default_rng([seed, j]).uniform(-jitter, jitter, size=(2, k))
        dx[[0, k - 1]] = 0.0  # boundary points move only along their side: the boundary is the square's
        if j in (0, k - 1):
            dy[:] = 0.0
        out[r, :, 0], out[r, :, 1] = (x + dx) / k, (j + dy) / k
    return out.reshape(-1, 2)


def grid_ply(path: Path, n_points: int, seed: int = 20241217, jitter: float = 0.2) -> Path:
    """A k x k jittered grid (k*k >= n_points) as binary PLY, each cell split along its locally Delaunay diagonal."""
    from delcheck.predicates import incircle

    if path.exists():
        return path
    k = int(np.ceil(np.sqrt(n_points)))
    n, m = k * k, 2 * (k - 1) * (k - 1)
    header = (
        "ply\nformat binary_little_endian 1.0\ncomment jittered grid, delcheck benchmarks/distributed_verify.py\n"
        f"element vertex {n}\nproperty double x\nproperty double y\nproperty double z\n"
        f"element face {m}\nproperty list uchar int vertex_indices\nend_header\n"
    )
    face = np.dtype([("n", "u1"), ("v", "<i4", (3,))])
    step = max(1, 2_000_000 // k)
    tmp = path.with_suffix(".tmp")
    with open(tmp, "wb") as f:
        f.write(header.encode())
        for j0 in range(0, k, step):
            xy = _rows_xy(k, j0, min(j0 + step, k), seed, jitter)
            xyz = np.zeros((len(xy), 3))
            xyz[:, :2] = xy
            f.write(xyz.tobytes())
        for j0 in range(0, k - 1, step):
            j1 = min(j0 + step, k - 1)
            xy = _rows_xy(k, j0, j1 + 1, seed, jitter)
            i = np.arange(k - 1)
            p00 = (np.arange(j0, j1)[:, None] * k + i[None, :]).reshape(-1)
            p10, p01, p11 = p00 + 1, p00 + k, p00 + k + 1
            base = j0 * k
            # Diagonal p00-p11 unless p01 is strictly inside the circle through p00, p10, p11 (exact).
            other = incircle(xy[p00 - base], xy[p10 - base], xy[p11 - base], xy[p01 - base]) > 0
            t = np.empty((2 * len(p00), 3), dtype=np.int64)
            t[0::2] = np.where(other[:, None], np.stack([p00, p10, p01], 1), np.stack([p00, p10, p11], 1))
            t[1::2] = np.where(other[:, None], np.stack([p10, p11, p01], 1), np.stack([p00, p11, p01], 1))
            rec = np.empty(len(t), dtype=face)
            rec["n"], rec["v"] = 3, t
            f.write(rec.tobytes())
    os.replace(tmp, path)
    return path


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _dask(name: str) -> list[str]:
    exe = os.path.join(os.path.dirname(sys.executable), "dask")
    return [exe, name] if os.path.exists(exe) else [sys.executable, "-m", "distributed.cli.dask_" + name]


class PeakRSS(threading.Thread):
    """The peak RSS (bytes) of each process tree, sampled until stopped."""

    def __init__(self, pids: list[int], every: float = 0.1) -> None:
        super().__init__(daemon=True)
        import psutil

        self.trees = [psutil.Process(p) for p in pids]
        self.peak = [0] * len(pids)
        self.every = every
        self.done = threading.Event()

    def run(self) -> None:
        import psutil

        while not self.done.is_set():
            for i, p in enumerate(self.trees):
                total = 0
                try:
                    for q in [p, *p.children(recursive=True)]:
                        total += q.memory_info().rss
                except psutil.Error:
                    pass
                self.peak[i] = max(self.peak[i], total)
            self.done.wait(self.every)


def timed(cmd: list[str], out: Path) -> tuple[float, int, int]:
    """Run ``cmd`` (stdout to ``out``); returns (wall seconds, peak RSS bytes sampled, exit code).

    (Not ``wait4``'s ``ru_maxrss``: Linux carries the forking parent's RSS into it across exec.)
    """
    with open(out, "wb") as f:
        t0 = time.perf_counter()
        p = subprocess.Popen(cmd, stdout=f, stderr=subprocess.PIPE)
        sampler = PeakRSS([p.pid], every=0.05)
        sampler.start()
        _, err = p.communicate()
        wall = time.perf_counter() - t0
        sampler.done.set()
        sampler.join()
    if p.returncode not in (0, 1):
        log(f"exit {p.returncode}: {err.decode().strip()[:500]}")
    return wall, sampler.peak[0], p.returncode


# The Python API with given partition sizes (the command line keeps the defaults): the JSON report on stdout.
_API_CLIENT = """
import sys
from distributed import Client
from delcheck.distributed import verify
from delcheck.report import render_json
address, path, points, triangles = sys.argv[1], sys.argv[2], int(sys.argv[3]), int(sys.argv[4])
with Client(address) as client:
    report = verify(path, client, points_per_partition=points, triangles_per_partition=triangles)
print(render_json(report))
sys.exit(report.exit_code)
"""


def on_cluster(
    path: Path, workers: int, memory_limit: str, work: Path, partitions: tuple[int, int] | None = None
) -> dict:
    port = _free_port()
    address = f"tcp://127.0.0.1:{port}"
    logf = open(work / f"cluster_{workers}.log", "w")  # noqa: SIM115 - closed below
    procs = [
        subprocess.Popen(
            _dask("scheduler") + ["--host", "127.0.0.1", "--port", str(port), "--dashboard-address", ":0"],
            stdout=logf,
            stderr=subprocess.STDOUT,
        )
    ]
    try:
        for w in range(workers):
            procs.append(
                subprocess.Popen(
                    _dask("worker")
                    + [address, "--nworkers", "1", "--nthreads", "1", "--memory-limit", memory_limit]
                    + ["--no-dashboard", "--local-directory", str(work / f"spill_{workers}_{w}")],
                    stdout=logf,
                    stderr=subprocess.STDOUT,
                )
            )
        from distributed import Client

        with Client(address, timeout="60s") as c:
            c.wait_for_workers(workers, timeout=120)
        sampler = PeakRSS([p.pid for p in procs[1:]])
        sampler.start()
        out = work / f"report_{path.stem}_{workers}{'_' + '_'.join(map(str, partitions)) if partitions else ''}.json"
        command = [sys.executable, "-m", "delcheck", "verify", "--scheduler", address, "--format", "json", str(path)]
        if partitions is not None:
            command = [sys.executable, "-c", _API_CLIENT, address, str(path), *map(str, partitions)]
        wall, client_rss, code = timed(command, out)
        sampler.done.set()
        sampler.join()
        return {"wall": wall, "client_rss": client_rss, "worker_rss": sampler.peak, "exit": code, "report": out}
    finally:
        for p in procs[::-1]:
            p.terminate()
        for p in procs:
            try:
                p.wait(timeout=30)
            except subprocess.TimeoutExpired:
                p.kill()
        logf.close()


def shuffled_ply(path: Path, grid: Path, seed: int = 1) -> Path:
    """``grid`` with its triangles in random order (cached): the worst order for the partitions' own pairing."""
    if path.exists():
        return path
    from delcheck.formats.ply import write_binary
    from delcheck.io import read_mesh

    data = read_mesh(grid)
    triangles = data.triangles[np.random.default_rng(seed).permutation(len(data.triangles))]
    tmp = path.with_suffix(".tmp.ply")
    write_binary(tmp, data.points, triangles.astype(np.int32), {})
    tmp.rename(path)
    return path


def _same_report(a: Path, b: Path) -> bool:
    ra, rb = json.loads(a.read_text()), json.loads(b.read_text())
    ra.pop("seconds"), rb.pop("seconds")
    return ra == rb


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--sizes", type=int, nargs="+", default=[10_000_000])
    ap.add_argument("--in-memory", type=int, nargs="*", default=[10_000_000], help="sizes also run in memory")
    ap.add_argument("--workers", type=int, nargs="+", default=[1, 2])
    ap.add_argument("--big-workers", type=int, nargs="+", default=[2], help="worker counts above 10M points")
    ap.add_argument("--memory-limit", default="2GB")
    ap.add_argument("--cache", type=Path, default=Path("/tmp/delcheck_distributed_bench"))
    ap.add_argument("--json", type=Path, default=None)
    ap.add_argument(
        "--partitions",
        nargs=2,
        type=int,
        metavar=("POINTS", "TRIANGLES"),
        default=None,
        help="also run the first size on 2 workers with these rows per partition (many partitions: many tasks)",
    )
    ap.add_argument(
        "--shuffled",
        action="store_true",
        help="also run the first size on 2 workers with its triangles in random order",
    )
    args = ap.parse_args(argv)
    args.cache.mkdir(parents=True, exist_ok=True)
    rows = []
    for size in args.sizes:
        t0 = time.perf_counter()
        path = grid_ply(args.cache / f"grid_{size}.ply", size)
        log(f"{path.name}: {path.stat().st_size / 1e9:.2f} GB ({time.perf_counter() - t0:.0f} s to make or find)")
        memory = None
        if size in args.in_memory:
            out = args.cache / f"report_{path.stem}_memory.json"
            wall, rss, code = timed([sys.executable, "-m", "delcheck", "verify", "--format", "json", str(path)], out)
            memory = out
            rows.append({"points": size, "run": "in memory", "wall": wall, "client_rss": rss, "exit": code})
            log(f"in memory: {wall:.1f} s, {rss / 1e6:.0f} MB, exit {code}")
        for w in args.workers if size <= 10_000_000 else args.big_workers:
            r = on_cluster(path, w, args.memory_limit, args.cache)
            r["same_as_in_memory"] = _same_report(r["report"], memory) if memory is not None else None
            r["report"] = str(r["report"])
            rows.append({"points": size, "run": f"{w} workers", **r})
            log(
                f"{w} workers: {r['wall']:.1f} s, client {r['client_rss'] / 1e6:.0f} MB, workers "
                + ", ".join(f"{x / 1e6:.0f} MB" for x in r["worker_rss"])
                + f", exit {r['exit']}"
            )
        if args.partitions is not None and size == args.sizes[0]:
            r = on_cluster(path, 2, args.memory_limit, args.cache, tuple(args.partitions))
            r["same_as_in_memory"] = _same_report(r["report"], memory) if memory is not None else None
            r["report"] = str(r["report"])
            points, triangles = args.partitions
            k, t = -(-size // points), -(-2 * size // triangles)
            rows.append({"points": size, "run": f"2 workers, ~{k} point and ~{t} triangle partitions", **r})
            log(f"{rows[-1]['run']}: {r['wall']:.1f} s, client {r['client_rss'] / 1e6:.0f} MB, exit {r['exit']}")
        if args.shuffled and size == args.sizes[0]:
            shuffled = shuffled_ply(args.cache / f"shuffled_{size}.ply", path)
            r = on_cluster(shuffled, 2, args.memory_limit, args.cache)
            r["same_as_in_memory"] = None  # another triangle order: other triangle ids in a report
            r["report"] = str(r["report"])
            rows.append({"points": size, "run": "2 workers, triangles in random order", **r})
            log(f"{rows[-1]['run']}: {r['wall']:.1f} s, client {r['client_rss'] / 1e6:.0f} MB, exit {r['exit']}")
    print("| points | run | wall (s) | client peak RSS (MB) | worker peak RSS (MB) | exit | report = in-memory |")
    print("|---:|---|---:|---:|---|---:|---|")
    for r in rows:
        workers = ", ".join(f"{x / 1e6:.0f}" for x in r.get("worker_rss", [])) or "-"
        same = {True: "yes", False: "NO", None: "-"}[r.get("same_as_in_memory")]
        print(
            f"| {r['points']:,} | {r['run']} | {r['wall']:.1f} | {r['client_rss'] / 1e6:.0f} | {workers} "
            f"| {r['exit']} | {same} |"
        )
    if args.json is not None:
        args.json.write_text(json.dumps(rows, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
