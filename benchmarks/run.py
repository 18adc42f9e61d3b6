"""delcheck against Shewchuk's Triangle, whole process against whole process.

    python benchmarks/run.py [--points 1e6] [--repeat 3] [--cases NAME ...]
                             [--points10m] [--out BENCHMARKS.md]
    python benchmarks/run.py --cases small verify-10m   # only the rows named

Generates the inputs once into benchmarks/.cache/ (fixed seeds, see
cases.py), then times every workload as a separate process, from start to
exit, alternating delcheck and its peer, after one untimed warm-up run of each
command. Before that warm-up, the workloads with a cold row run delcheck once
more as the first run after a fresh install would (nothing is compiled at run
time: the C extension is built at install, and the bytecode is written
beforehand as pip writes it). Reports the median wall
time of --repeat runs, the ratio delcheck/peer and whether the goal is met;
peak RSS and process time (user+sys) come from os.wait4's rusage of each
child. The process-time rows run at least CPU_REPEAT times (they take a
fraction of a second each, and process time on a shared machine is noisy).
See benchmarks/README.md.
"""

from __future__ import annotations

import argparse
import datetime
import os
import platform
import re
import shlex
import statistics
import subprocess
import sys
import tempfile
import threading
import time
from dataclasses import dataclass, field
from importlib import metadata
from pathlib import Path

import install_size  # benchmarks/install_size.py, beside this script

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent

DELCHECK = [sys.executable, "-m", "delcheck"]
PEER = [sys.executable, str(HERE / "peer.py")]

ALL_CASES = [
    "verify-ply",
    "verify-obj",
    "repair-flipped",
    "repair-sweep",
    "verify-grid",
    "memory",
    "verify-10m",
    "startup",
    "help",
    "small",
    "plot-png",
    "install-size",
]
# "startup" is the two process-time rows, "help" and "small" (`delcheck verify` of 1000 vertices)
STARTUP_ROWS = ("help", "small")
CPU_REPEAT = 15


# ------------------------------------------------------------------ running one process


@dataclass
class Run:
    wall: float
    cpu: float  # user + sys of the child
    rss_mb: float  # peak resident set size of the child
    rc: int
    err: str  # last non-empty stderr line


def run_once(cmd: list[str], timeout: float, env: dict | None = None) -> Run:
    """Run cmd to completion; wall clock from spawn to exit, rusage of exactly this child."""
    with tempfile.TemporaryFile() as out, tempfile.TemporaryFile() as err:
        t0 = time.perf_counter()
        p = subprocess.Popen(
            cmd,
            stdin=subprocess.DEVNULL,
            stdout=out,
            stderr=err,
            cwd=ROOT,
            env=None if env is None else dict(os.environ, **env),
        )
        timer = threading.Timer(timeout, p.kill)
        timer.start()
        try:
            _, status, ru = os.wait4(p.pid, 0)
        finally:
            timer.cancel()
        wall = time.perf_counter() - t0
        p.returncode = os.waitstatus_to_exitcode(status)
        err.seek(0)
        lines = [ln for ln in err.read().decode("utf-8", "replace").splitlines() if ln.strip()]
    last = lines[-1].strip().replace(str(ROOT) + os.sep, "") if lines else ""
    if p.returncode < 0:
        last = f"killed by signal {-p.returncode}" + (f" (timeout {timeout:.0f} s)" if wall >= timeout else "")
    return Run(wall, ru.ru_utime + ru.ru_stime, ru.ru_maxrss / 1024.0, p.returncode, last[:200])


@dataclass
class Side:
    cmd: list[str]
    expect: int = 0
    runs: list[Run] = field(default_factory=list)
    failed: str | None = None  # why it was not timed
    unexpected: set = field(default_factory=set)  # unexpected exit codes seen
    cold: Run | None = None  # the first run after a fresh install (before any other run of the command)

    def median(self, attr="wall"):
        return statistics.median(getattr(r, attr) for r in self.runs) if self.runs else None

    def peak(self, attr="rss_mb"):
        return max(getattr(r, attr) for r in self.runs) if self.runs else None


@dataclass
class Workload:
    name: str
    label: str
    delcheck: Side
    peer: Side | None
    goal: float | None = None  # ratio delcheck/peer
    mem_goal_mb: float | None = None
    cpu_goal: float | None = None  # absolute process time of delcheck
    wall_goal: float | None = None  # absolute wall time of delcheck (no peer)
    output: Path | None = None  # repair: delcheck's output file, checked afterwards
    peer_output: Path | None = None
    notes: list[str] = field(default_factory=list)
    cold_goal: float | None = None  # ratio of delcheck's cold run to the peer's median; None: no cold run


def _fmt_cmd(cmd):
    rel = []
    for a in cmd:
        if a == sys.executable:
            rel.append("python")
            continue
        try:
            rel.append(os.path.relpath(a, ROOT) if os.path.isabs(a) else a)
        except ValueError:
            rel.append(a)
    return shlex.join(rel)


def _check(side: Side, r: Run) -> None:
    if r.rc != side.expect:
        side.unexpected.add(r.rc)


def _fail_reason(r: Run) -> str:
    return f"exit {r.rc}: {r.err}" if r.err else f"exit {r.rc}"


def measure(w: Workload, repeat: int, timeout: float) -> None:
    sides = [s for s in (w.delcheck, w.peer) if s is not None]
    if w.cpu_goal is not None:
        repeat = max(repeat, CPU_REPEAT)

    def clean(s=None):
        """Remove the output of side s (of both when None) before it runs."""
        for side, o in ((w.delcheck, w.output), (w.peer, w.peer_output)):
            if o is not None and (s is None or s is side):
                o.unlink(missing_ok=True)

    if w.cold_goal is not None:  # the first run after a fresh install: before any other run of the command
        clean(w.delcheck)
        r = run_once(w.delcheck.cmd, timeout)
        _check(w.delcheck, r)
        w.delcheck.cold = r
        print(f"  cold {_fmt_cmd(w.delcheck.cmd)}: {r.wall:.2f} s, {r.cpu:.2f} s cpu, exit {r.rc}", flush=True)
    # warm-up: one untimed run of each command (page cache)
    for s in sides:
        clean(s)
        r = run_once(s.cmd, timeout)
        print(f"  warm-up {_fmt_cmd(s.cmd)}: {r.wall:.2f} s, exit {r.rc}", flush=True)
        _check(s, r)
        # an error exit (2 usage/unreadable, 3 invalid, 4 internal, signal) means: do not time it
        if r.rc != s.expect and (r.rc not in (0, 1) or s is w.peer):
            s.failed = _fail_reason(r)
            print(f"    failed: {s.failed}", flush=True)
    for i in range(repeat):
        for s in sides:
            if s.failed:
                continue
            clean(s)
            r = run_once(s.cmd, timeout)
            _check(s, r)
            s.runs.append(r)
            print(
                f"  run {i + 1}/{repeat} {'delcheck' if s is w.delcheck else 'peer    '}: {r.wall:.3f} s wall, "
                f"{r.cpu:.3f} s cpu, {r.rss_mb:.0f} MB, exit {r.rc}",
                flush=True,
            )
            if r.rc < 0 or (r.rc != s.expect and r.rc not in (0, 1)):
                s.failed = _fail_reason(r)
                print(f"    failed: {s.failed}", flush=True)
    # repair: check the output delcheck wrote (untimed)
    if w.output is not None and not w.delcheck.failed and w.delcheck.runs:
        if not w.output.exists():
            w.notes.append("no output file written")
        else:
            r = run_once(DELCHECK + ["verify", "--max-rows", "0", str(w.output)], timeout)
            if r.rc != 0:
                w.notes.append(f"output not Delaunay per `delcheck verify` (exit {r.rc})")
            if w.peer_output is not None and w.peer_output.exists():
                a, b = _ply_faces(w.output), _ply_faces(w.peer_output)
                if a != b:
                    w.notes.append(f"output has {a} triangles, Triangle's {b}")
    clean()


def _ply_faces(path: Path):
    with open(path, "rb") as f:
        head = f.read(4096).split(b"end_header")[0].decode("ascii", "replace")
    m = re.search(r"element face (\d+)", head)
    return int(m.group(1)) if m else None


# ------------------------------------------------------------------ the --help import check


def imports_of_help(timeout: float) -> list[str]:
    """Heavy modules that `python -X importtime -m delcheck --help` imports."""
    p = subprocess.run(
        [sys.executable, "-X", "importtime", "-m", "delcheck", "--help"],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=timeout,
    )
    seen = set()
    for line in p.stderr.splitlines():
        if line.startswith("import time:") and "|" in line:
            name = line.rsplit("|", 1)[1].strip()
            top = name.split(".")[0]
            if top in ("numpy", "meshio", "scipy", "rich"):
                seen.add(top)
    return sorted(seen)


# ------------------------------------------------------------------ machine details


def _loadavg() -> str:
    try:
        return " ".join(open("/proc/loadavg").read().split()[:3])
    except OSError:
        return "unknown"


def machine() -> list[tuple[str, str]]:
    cpu = "unknown"
    try:
        for line in open("/proc/cpuinfo"):
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    ram = "unknown"
    try:
        for line in open("/proc/meminfo"):
            if line.startswith("MemTotal"):
                ram = f"{int(line.split()[1]) / 1024**2:.1f} GiB"
    except OSError:
        pass
    try:
        usable = len(os.sched_getaffinity(0))
    except AttributeError:
        usable = os.cpu_count()

    def ver(pkg):
        try:
            return metadata.version(pkg)
        except metadata.PackageNotFoundError:
            return "not installed"

    def git(*args):
        try:
            return subprocess.run(["git", *args], cwd=ROOT, capture_output=True, text=True, timeout=10).stdout.strip()
        except (OSError, subprocess.SubprocessError):
            return ""

    commit = git("rev-parse", "--short", "HEAD") or "unknown"
    dirty = git("status", "--porcelain", "--", "src")
    return [
        ("CPU", cpu),
        ("cores", f"{os.cpu_count()} logical, {usable} usable by this process"),
        ("RAM", ram),
        ("OS", platform.platform()),
        ("Python", platform.python_version()),
        ("numpy", ver("numpy")),
        ("triangle", ver("triangle")),
        ("meshio", ver("meshio")),
        ("delcheck", f"{ver('delcheck')}, commit {commit}" + (" with uncommitted changes in src/" if dirty else "")),
        ("load average (1, 5, 15 min)", _loadavg()),
        ("date", datetime.datetime.now().astimezone().strftime("%Y-%m-%d %H:%M %Z")),
    ]


# ------------------------------------------------------------------ the report


def _s(x, digits=3):
    return "—" if x is None else f"{x:.{digits}f}"


def _status(side: Side | None) -> str:
    if side is None:
        return ""
    if side.failed:
        return f"failed: {side.failed}"
    if side.unexpected:
        return "unexpected exit " + ", ".join(map(str, sorted(side.unexpected)))
    return ""


def summary_rows(workloads: list[Workload], help_imports) -> list[list[str]]:
    rows = []
    for w in workloads:
        d, p = w.delcheck, w.peer
        flags = []
        if d.failed or d.unexpected:
            flags.append("delcheck " + _status(d))
        if p is not None and (p.failed or p.unexpected):
            flags.append("peer " + _status(p))
        flags += w.notes
        if w.name == "memory":
            dm, pm = d.peak(), (p.peak() if p else None)
            ok = dm is not None and dm <= w.mem_goal_mb
            rows.append(
                [
                    w.label,
                    "—" if dm is None else f"{dm:.0f} MB",
                    "—" if pm is None else f"{pm:.0f} MB",
                    "—" if dm is None or not pm else f"{dm / pm:.2f}×",
                    f"≤ {w.mem_goal_mb:.0f} MB",
                    _met(ok, d, flags),
                ]
            )
            continue
        if w.cpu_goal is not None:
            dc = d.median("cpu")
            pc = p.median("cpu") if p and p.runs else None
            ok = dc is not None and dc <= w.cpu_goal
            goal = f"≤ {w.cpu_goal} s cpu"
            if w.name == "help":
                goal += ", no numpy/meshio import"
                bad = [m for m in (help_imports or []) if m in ("numpy", "meshio")]
                if help_imports is None:
                    flags.append("import check not run")
                elif bad:
                    ok = False
                    flags.append("imports " + ", ".join(bad))
            rows.append(
                [w.label, _s(dc), _s(pc), "—" if dc is None or not pc else f"{dc / pc:.2f}×", goal, _met(ok, d, flags)]
            )
            continue
        if w.wall_goal is not None:
            dw = d.median()
            ok = dw is not None and dw <= w.wall_goal
            rows.append([w.label, _s(dw), "—", "—", f"≤ {w.wall_goal} s", _met(ok, d, flags)])
            continue
        dw, pw = d.median(), (p.median() if p else None)
        ratio = dw / pw if dw is not None and pw else None
        ok = ratio is not None and ratio <= w.goal
        goal = f"≤ {_ratio(w.goal)}×"
        if w.mem_goal_mb is not None:
            goal += f", ≤ {w.mem_goal_mb / 1000:.0f} GB"
            if d.peak() is not None:
                flags.append(f"peak {d.peak():.0f} MB")
                ok = ok and d.peak() <= w.mem_goal_mb
        rows.append([w.label, _s(dw), _s(pw), "—" if ratio is None else f"{ratio:.2f}×", goal, _met(ok, d, flags)])
        if w.cold_goal is not None and d.cold is not None:
            cw = d.cold.wall
            cold_ratio = cw / pw if pw else None
            cold_ok = cold_ratio is not None and cold_ratio <= w.cold_goal and d.cold.rc == d.expect
            cold_flags = [] if d.cold.rc == d.expect else [f"cold run exit {d.cold.rc}"]
            rows.append(
                [
                    w.label + ", first run after a fresh install (cold)",
                    _s(cw),
                    _s(pw),
                    "—" if cold_ratio is None else f"{cold_ratio:.2f}×",
                    f"≤ {_ratio(w.cold_goal)}×",
                    _met(cold_ok, d, cold_flags),
                ]
            )
    return rows


def _ratio(goal: float) -> str:
    """A goal ratio as the issue writes it: 1.0, 1.5, 0.25."""
    return f"{goal:.1f}" if round(goal, 1) == goal else f"{goal:.2f}"


def _met(ok: bool, d: Side, flags: list[str]) -> str:
    if d.failed:
        text = f"failed: {d.failed}"
        rest = [f for f in flags if not f.startswith("delcheck failed")]
        return "; ".join([text] + rest).replace("|", "\\|")
    text = "yes" if ok else "**no**"
    return (text + (" (" + "; ".join(flags) + ")" if flags else "")).replace("|", "\\|")


def detail_rows(workloads: list[Workload]) -> list[list[str]]:
    rows = []
    for w in workloads:
        for who, s in (("delcheck", w.delcheck), ("peer", w.peer)):
            if s is None or w.name == "memory":
                continue
            if s.cold is not None:
                rows.append(
                    [
                        w.label,
                        f"{who}, cold",
                        f"`{_fmt_cmd(s.cmd)}`",
                        _s(s.cold.wall),
                        "(one run)",
                        _s(s.cold.cpu),
                        f"{s.cold.rss_mb:.0f}",
                        str(s.cold.rc),
                    ]
                )
            if s.runs:
                walls = [r.wall for r in s.runs]
                rows.append(
                    [
                        w.label,
                        who,
                        f"`{_fmt_cmd(s.cmd)}`",
                        _s(statistics.median(walls)),
                        f"{min(walls):.3f} – {max(walls):.3f}",
                        _s(s.median("cpu")),
                        f"{s.peak():.0f}",
                        ", ".join(str(r.rc) for r in s.runs),
                    ]
                )
            else:
                rows.append(
                    [
                        w.label,
                        who,
                        f"`{_fmt_cmd(s.cmd)}`",
                        "—",
                        "—",
                        "—",
                        "—",
                        (s.failed or "not run").replace("|", "\\|"),
                    ]
                )
    return rows


def table(header, rows) -> str:
    out = ["| " + " | ".join(header) + " |", "|" + "|".join("---" for _ in header) + "|"]
    out += ["| " + " | ".join(r) + " |" for r in rows]
    return "\n".join(out)


INTRO = """\
# Benchmarks

delcheck against [Triangle](https://www.cs.cmu.edu/~quake/triangle.html)
(Shewchuk's, through the `triangle` Python binding), each workload timed as a
whole process from start to exit, as a user would run it. Re-run with:

```sh
{command}
```

(`benchmarks/README.md` has the options and how long a run takes.) The inputs
are generated once with fixed seeds into `benchmarks/.cache/` (git-ignored) by
`benchmarks/cases.py`: N uniform random points in the unit square and their
Delaunay triangulation by Triangle, as binary PLY and as OBJ text; the same
mesh with 10% of its interior edges flipped (convex flips only); an x-sorted
sweep triangulation of the same points (every point joined to the hull edges
it sees: far from Delaunay, about 13 flips per vertex); a 1000 x 1000 grid
with coordinates i*0.001 split by parallel diagonals, so every interior
diagonal is exactly cocircular; and 1000 random points for the start-up row.
The peers (`benchmarks/peer.py`) load the same arrays from `.npy` files:

* **verify rows**: Triangle's own exact check of the given triangulation,
  `triangle.triangulate({{'vertices': p, 'triangles': t}}, 'rCQ')`.
* **repair rows**: Triangle rebuilding the Delaunay triangulation from the
  points alone (`'Q'`), then writing binary PLY with a numpy writer; delcheck
  repairs the given mesh and writes binary PLY. After the timed runs, the
  harness checks delcheck's output with `delcheck verify` and compares its
  triangle count with Triangle's (untimed).
* **memory row**: the peak resident set size of the `verify` binary-PLY runs.
* **install-size row**: `benchmarks/install_size.py`: a fresh virtual
  environment, `pip install .` without extras (the C extension built), and
  the megabytes that added to its site-packages.
* **start-up rows**: process time (user + sys) of `delcheck --help`, which
  must import neither numpy nor meshio (checked with `python -X importtime`),
  and of `delcheck verify` on a 1000-vertex binary PLY; the peer column is
  Triangle's rCQ check on the same 1000 points, for scale.

Times are wall-clock seconds, the median of {repeat} run(s) (of {cpu_repeat} for the
process-time rows), delcheck and its peer alternating,
after one untimed warm-up run of each command. The cold rows are one run
each of delcheck, made before that warm-up as the first run after a fresh
install: bytecode already written as `pip install` writes it, the C
extension built at install (nothing is compiled or cached at run time); the
file cache of the input is warm. The peer column of a cold row is the peer's
usual median. The ratio is delcheck/peer: below 1 means delcheck is faster. "met?" also flags any
unexpected exit code (verify of a Delaunay mesh must exit 0, repair must exit
0) and any workload whose command failed.
"""


def install_size_row(size: dict | None) -> list[list[str]]:
    """The install-size row (benchmarks/install_size.py), when it was measured."""
    if size is None:
        return []
    parts = ", ".join(f"{k} {v:.1f}" for k, v in size["by_distribution_mb"].items())
    ok = size["total_mb"] <= install_size.GOAL_MB
    return [
        [
            f"install size of delcheck and its required dependencies, MB ({parts})",
            f"{size['total_mb']:.0f} MB",
            "—",
            "—",
            f"≤ {install_size.GOAL_MB} MB",
            "yes" if ok else "**no**",
        ]
    ]


def report(workloads, args, help_imports, gen_seconds, size=None) -> str:
    command = "python benchmarks/run.py " + shlex.join(args.argv)
    parts = [
        INTRO.format(command=command.strip(), repeat=args.repeat, cpu_repeat=max(args.repeat, CPU_REPEAT)),
        "## Results\n",
        table(
            ["workload", "delcheck (s)", "peer (s)", "ratio", "goal", "met?"],
            summary_rows(workloads, help_imports) + install_size_row(size),
        ),
        "",
    ]
    parts += ["Exact command: `" + command.strip() + "`", ""]
    parts += [
        "## Every run\n",
        table(
            [
                "workload",
                "who",
                "command",
                "median wall (s)",
                "min – max (s)",
                "median cpu (s)",
                "peak RSS (MB)",
                "exit codes",
            ],
            detail_rows(workloads),
        ),
        "",
    ]
    if help_imports is not None:
        parts += [
            f"`delcheck --help` imports of note: {', '.join(help_imports) or 'none'} (of numpy, meshio, scipy, rich).",
            "",
        ]
    parts += [
        "## Machine\n",
        table(["", ""], [[k, v] for k, v in machine()]),
        "",
        f"Peak RSS of an empty `python -c pass` child, the floor of every RSS figure: {args.rss_floor:.0f} MB.",
        "",
        f"Load average when the run started: {args.load_start}; other processes on the machine "
        "compete with both sides alike (they alternate), but they make the wall times noisier.",
        "",
        (
            "The inputs were already in the cache."
            if not gen_seconds
            else f"Generating the inputs (not timed above) took {gen_seconds:.0f} s on this run."
        ),
        "",
    ]
    return "\n".join(parts)


# ------------------------------------------------------------------ main


def _compile_bytecode() -> None:
    """Write delcheck's bytecode, as ``pip install`` does, so no run compiles its sources.

    An editable install under ``PYTHONDONTWRITEBYTECODE`` would otherwise
    compile every module in every timed process.
    """
    import importlib.util

    spec = importlib.util.find_spec("delcheck")  # locates the package without importing it
    if spec is not None and spec.submodule_search_locations:
        for where in spec.submodule_search_locations:
            subprocess.run([sys.executable, "-m", "compileall", "-q", where], check=True)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--points", type=float, default=1e6, help="random points N (default 1e6)")
    ap.add_argument("--repeat", type=int, default=3, help="timed runs of each command (default 3)")
    ap.add_argument(
        "--cases",
        nargs="+",
        default=None,
        metavar="NAME",
        help=f"workloads to run, of: {', '.join(ALL_CASES)}; startup is help and small (default: all but verify-10m)",
    )
    ap.add_argument("--points10m", action="store_true", help="also run the 10M-point verify workload (verify-10m)")
    ap.add_argument("--out", type=Path, default=None, help="also write the report to this markdown file")
    ap.add_argument("--cache", type=Path, default=HERE / ".cache", help="where the inputs are generated")
    ap.add_argument("--timeout", type=float, default=900, help="seconds before one run is killed")
    args = ap.parse_args(argv)
    args.argv = sys.argv[1:] if argv is None else list(argv)
    n = int(args.points)
    cases = [c for s in (args.cases or ALL_CASES) for c in s.split(",") if c]
    unknown = set(cases) - set(ALL_CASES)
    if unknown:
        ap.error(f"unknown case(s): {', '.join(sorted(unknown))}")
    if args.cases is None and not args.points10m:
        cases.remove("verify-10m")
    if args.points10m and "verify-10m" not in cases:
        cases.append("verify-10m")
    if "startup" in cases:
        cases += STARTUP_ROWS
    cases = list(dict.fromkeys(cases))

    _compile_bytecode()
    # generation runs in its own process: the harness stays small (no numpy), because a child's
    # peak RSS as rusage reports it starts from the RSS of the process it was spawned from
    args.load_start = _loadavg()
    t0 = time.perf_counter()
    cache = args.cache.resolve()
    need_random = {"verify-ply", "verify-obj", "repair-flipped", "repair-sweep", "memory", "plot-png"} & set(cases)
    rnd = cache / f"random_{n}" if need_random else None
    fixed = cache / "fixed" if {"verify-grid", "small"} & set(cases) else None
    big = cache / "random_10000000" if "verify-10m" in cases else None
    gen = [sys.executable, str(HERE / "cases.py"), "--cache", str(cache)]
    generated = any(not (d / "meta.json").exists() for d in (rnd, fixed, big) if d is not None)
    if rnd is not None:
        subprocess.run(gen + [str(n)] + (["--fixed"] if fixed else []), check=True)
    elif fixed is not None:
        subprocess.run(gen + ["--fixed"], check=True)
    if big is not None:
        subprocess.run(gen + ["1e7", "--delaunay-only"], check=True)
    gen_seconds = time.perf_counter() - t0 if generated else 0.0
    outdir = cache / "out"
    outdir.mkdir(parents=True, exist_ok=True)
    label_n = f"{n / 1e6:g}M" if n >= 1_000_000 else f"{n / 1e3:g}k"

    def verify(d, name, fmt="ply"):
        return Side(DELCHECK + ["verify", str(d / f"{name}.{fmt}")])

    def peer_verify(d, name):
        return Side(PEER + ["verify", str(d / f"{name}.points.npy"), str(d / f"{name}.triangles.npy")])

    workloads: list[Workload] = []
    if "verify-ply" in cases or "memory" in cases:
        workloads.append(
            Workload(
                "verify-ply",
                f"`delcheck verify` binary PLY ({label_n})",
                verify(rnd, "delaunay"),
                peer_verify(rnd, "delaunay"),
                goal=0.5,
                cold_goal=1.0,
            )
        )
    if "verify-obj" in cases:
        workloads.append(
            Workload(
                "verify-obj",
                f"`delcheck verify` OBJ ({label_n})",
                verify(rnd, "delaunay", "obj"),
                peer_verify(rnd, "delaunay"),
                goal=1.5,
            )
        )
    for key, name, label, goal in (
        ("repair-flipped", "flipped10", "10% flipped", 0.7),
        ("repair-sweep", "sweep", "sweep triangulation", 1.2),
    ):
        if key in cases:
            cold = 1.0 if key == "repair-flipped" else None
            out, pout = outdir / f"delcheck_{name}.ply", outdir / f"peer_{name}.ply"
            workloads.append(
                Workload(
                    key,
                    f"`delcheck repair` {label} → PLY ({label_n})",
                    Side(DELCHECK + ["repair", str(rnd / f"{name}.ply"), str(out)]),
                    Side(PEER + ["rebuild", str(rnd / f"{name}.points.npy"), str(pout)]),
                    goal=goal,
                    output=out,
                    peer_output=pout,
                    cold_goal=cold,
                )
            )
    if "verify-grid" in cases:
        workloads.append(
            Workload(
                "verify-grid",
                "`delcheck verify` 1000×1000 cocircular grid",
                verify(fixed, "grid"),
                peer_verify(fixed, "grid"),
                goal=1.0,
            )
        )
    if "verify-10m" in cases:
        workloads.append(
            Workload(
                "verify-10m",
                "`delcheck verify` binary PLY (10M)",
                verify(big, "delaunay"),
                peer_verify(big, "delaunay"),
                goal=0.25,
                mem_goal_mb=6000,
            )
        )
    if "plot-png" in cases:
        out = outdir / "delcheck_flipped10.png"
        workloads.append(
            Workload(
                "plot-png",
                f"`delcheck plot` 10% flipped → PNG ({label_n})",
                Side(DELCHECK + ["plot", str(rnd / "flipped10.ply"), str(out)]),
                None,
                wall_goal=3.0,
                output=None,
            )
        )
    if "help" in cases:
        workloads.append(
            Workload("help", "`delcheck --help` (process time)", Side(DELCHECK + ["--help"]), None, cpu_goal=0.5)
        )
    if "small" in cases:
        workloads.append(
            Workload(
                "small",
                "`delcheck verify` 1k vertices (process time)",
                verify(fixed, "small"),
                peer_verify(fixed, "small"),
                cpu_goal=0.25,
            )
        )

    for w in workloads:
        print(f"== {w.name}", flush=True)
        measure(w, args.repeat, args.timeout)
    help_imports = imports_of_help(args.timeout) if "help" in cases else None
    args.rss_floor = run_once([sys.executable, "-c", "pass"], args.timeout).rss_mb

    if "memory" in cases:
        ply = next(w for w in workloads if w.name == "verify-ply")
        mem = Workload(
            "memory",
            f"peak memory of `delcheck verify` binary PLY ({label_n})",
            ply.delcheck,
            ply.peer,
            mem_goal_mb=400,
        )
        idx = workloads.index(ply) + 1
        if "verify-ply" not in cases:
            workloads.remove(ply)
            idx -= 1
        workloads.insert(idx, mem)
    # rows in the order of the brief (goals: issue 12's targets)
    order = {
        k: i
        for i, k in enumerate(
            [
                "verify-ply",
                "verify-obj",
                "repair-flipped",
                "repair-sweep",
                "verify-grid",
                "memory",
                "verify-10m",
                "help",
                "small",
                "plot-png",
            ]
        )
    }
    workloads.sort(key=lambda w: order[w.name])

    size = None
    if "install-size" in cases:
        print("== install-size", flush=True)
        size = install_size.measure()
    text = report(workloads, args, help_imports, gen_seconds, size)
    print()
    print(text)
    if args.out is not None:
        args.out.write_text(text.rstrip("\n") + "\n" + kept_sections(args.out))
        print(f"wrote {args.out}")
    return 0


# Sections of BENCHMARKS.md that other scripts write (each names its command); --out keeps them.
KEPT_SECTIONS = ("## Distributed verify",)


def kept_sections(out: Path) -> str:
    """The part of ``out`` from the first of :data:`KEPT_SECTIONS` on, or nothing."""
    old = out.read_text() if out.exists() else ""
    starts = [i for i in (old.find("\n" + head) for head in KEPT_SECTIONS) if i >= 0]
    return old[min(starts) :] if starts else ""


if __name__ == "__main__":
    sys.exit(main())
