"""Run the ``delcheck`` console script in a subprocess, paused at a chosen point, and signal it there.

The interrupt tests need a signal to land at a known moment (during the
write of the output, during the check, after it), not after a guessed delay.
:func:`start` runs ``delcheck.cli.entry()`` with one function of delcheck
wrapped: when it is called, the wrapper (optionally after writing part of a
file) writes a "ready" file and waits until the test writes a "go" file. The
test signals the process meanwhile and then lets it go on.

Pause points (``where``):

* ``"write"``: :func:`delcheck.io._write_fast`, the OBJ/OFF/PLY writer of
  :func:`delcheck.io.write_mesh`, slowed: it writes the whole file, cuts it
  to half its length, pauses, and writes it whole again. "ready" holds the
  path it was writing to.
* ``"check"``: :func:`delcheck.files.verify_file` (verify's job), before the check.
* ``"render"``: :func:`delcheck.report.render_json`, after the job returned.
"""

from __future__ import annotations

import os
import subprocess
import sys
import time
from pathlib import Path

DRIVER = r"""
import os, sys, time
from pathlib import Path

where, ready, go = sys.argv[1], Path(sys.argv[2]), Path(sys.argv[3])


def pause(note=""):
    staging = ready.with_name(ready.name + ".staging")
    staging.write_text(note)
    os.replace(staging, ready)
    deadline = time.monotonic() + 120
    while not go.exists():
        if time.monotonic() > deadline:
            os._exit(99)  # the test never said go
        time.sleep(0.005)


def wrap(module, name, around=None):
    real = getattr(module, name)

    def wrapper(*args, **kwargs):
        if around is not None:
            return around(real, *args, **kwargs)
        pause()
        return real(*args, **kwargs)

    setattr(module, name, wrapper)


if where == "write":
    import delcheck.io as dio

    def slowed(real, tmp, *args, **kwargs):
        written = real(tmp, *args, **kwargs)
        if not written:
            os._exit(98)  # the fast writer declined: nothing to slow down
        data = Path(tmp).read_bytes()
        with open(tmp, "r+b") as f:
            f.truncate(len(data) // 2)
        pause(str(tmp))
        Path(tmp).write_bytes(data)
        return written

    wrap(dio, "_write_fast", around=slowed)
elif where == "check":
    import delcheck.files
    wrap(delcheck.files, "verify_file")
elif where == "render":
    import delcheck.report
    wrap(delcheck.report, "render_json")
else:
    raise SystemExit(f"unknown pause point {where}")

sys.argv = ["delcheck", *sys.argv[4:]]
from delcheck.cli import entry

entry()
"""


def sigint_as_on_a_terminal() -> None:
    """For a child process: SIGINT's default action, as a shell gives a foreground command.

    A shell starts background jobs with SIGINT ignored, and Python (so
    delcheck) keeps ignoring it then; the tests must not depend on how they
    were started.
    """
    import signal

    signal.signal(signal.SIGINT, signal.SIG_DFL)


class Paused:
    """A delcheck process stopped at its pause point (see :func:`start`)."""

    def __init__(self, proc: subprocess.Popen, ready: Path, go: Path):
        self.proc, self.ready, self.go = proc, ready, go

    def wait_ready(self, timeout: float = 120.0) -> str:
        """Wait until the process is at its pause point; return the note it left (a path for "write")."""
        deadline = time.monotonic() + timeout
        while not self.ready.exists():
            if self.proc.poll() is not None:
                out, err = self.proc.communicate()
                raise AssertionError(f"delcheck exited {self.proc.returncode} before its pause point: {err[-2000:]}")
            if time.monotonic() > deadline:
                self.proc.kill()
                raise AssertionError("delcheck did not reach its pause point")
            time.sleep(0.005)
        return self.ready.read_text()

    def resume(self, timeout: float = 120.0) -> tuple[int, str, str]:
        """Let it go on; return (exit code, stdout, stderr)."""
        self.go.write_text("")
        out, err = self.proc.communicate(timeout=timeout)
        return self.proc.returncode, out, err


def start(where: str, args: list, tmp_path: Path) -> Paused:
    """Start ``delcheck ARGS`` in a subprocess that pauses at ``where`` (control files in ``tmp_path/paused-control``)."""
    control = tmp_path / "paused-control"  # beside the files under test, not among them
    control.mkdir(exist_ok=True)
    ready, go = control / "ready", control / "go"
    for p in (ready, go):
        if p.exists():
            p.unlink()
    driver = control / "driver.py"
    driver.write_text(DRIVER)
    proc = subprocess.Popen(
        [sys.executable, str(driver), where, str(ready), str(go), *map(str, args)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env=dict(os.environ),
        preexec_fn=sigint_as_on_a_terminal,
    )
    return Paused(proc, ready, go)
