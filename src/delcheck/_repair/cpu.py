"""Is a second core idle for a second thread, and a thread that hands back its result or failure.

Repair runs a second thread (the speculative rebuild, the self-check beside
the write, the flips' two regions) only when a core is free for it: two busy
threads on one free core are slower than one. The results never depend on it.
"""

from __future__ import annotations

import os
import threading
import time
from collections.abc import Callable
from typing import Any

from ..engine import threads_setting


def cpu_times() -> tuple[float, float] | None:
    """Busy CPU seconds of the machine and of this process so far (``/proc/stat``), or None."""
    try:
        with open("/proc/stat", "rb") as f:
            fields = f.readline().split()
        ticks = [int(x) for x in fields[1:9]]  # user nice system idle iowait irq softirq steal
        hz = os.sysconf("SC_CLK_TCK")
    except (OSError, ValueError, AttributeError):
        return None
    if not fields or fields[0] != b"cpu" or len(ticks) < 5 or hz <= 0:
        return None
    return (sum(ticks) - ticks[3] - ticks[4]) / hz, time.process_time()


class _CpuSample:
    """The last look at the CPU times: when, what they were, and the answer computed then."""

    def __init__(self) -> None:
        self.when = time.monotonic()
        self.times = cpu_times()
        self.answer: float | None = None


_last = _CpuSample()


def others_cores() -> float | None:
    """How many cores other processes kept busy, on average, since the last call (or the import).

    None when unknown; a call less than 0.1 s after the previous one repeats its answer.
    """
    now, sample = time.monotonic(), cpu_times()
    if sample is None or _last.times is None:
        return None
    if now - _last.when < 0.1:
        return _last.answer
    before = _last.times
    _last.answer = max(0.0, (sample[0] - before[0]) - (sample[1] - before[1])) / (now - _last.when)
    _last.when, _last.times = now, sample
    return _last.answer


def second_core_idle() -> bool:
    """Is a second core idle, for a second thread?

    Idle: other processes left at least half a core free beside one for
    this process, since the last look (:func:`others_cores`); when that
    cannot be measured, the 1-minute load average does. The environment
    variable ``DELCHECK_THREADS`` (:func:`delcheck.engine.threads_setting`)
    overrides both: ``0`` never, ``2`` whenever there are two cores.
    """
    setting = threads_setting()
    if setting == 0:
        return False
    try:
        cores = len(os.sched_getaffinity(0))
    except (AttributeError, OSError):
        cores = os.cpu_count() or 1
    if cores < 2:
        return False
    if setting is not None and setting >= 2:
        return True
    others = others_cores()
    if others is not None:
        return cores - others - 1 >= 0.5
    try:
        load = os.getloadavg()[0]
    except (AttributeError, OSError):
        load = 0.0
    return load < cores - 0.5


class Background:
    """``fn()`` in a second thread (compiled kernels release the GIL); :meth:`result` re-raises its failure."""

    def __init__(self, fn: Callable[[], Any], name: str):
        self._out: Any = None
        self._exc: BaseException | None = None
        self.seconds = 0.0

        def run() -> None:
            t = time.perf_counter()
            try:
                self._out = fn()
            except BaseException as exc:  # noqa: BLE001 - re-raised by result()
                self._exc = exc
            self.seconds = time.perf_counter() - t

        self._thread = threading.Thread(target=run, name=name, daemon=True)
        self._thread.start()

    def join(self) -> None:
        self._thread.join()

    def result(self) -> Any:
        self._thread.join()
        if self._exc is not None:
            raise self._exc
        return self._out
