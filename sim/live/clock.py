"""Clocks for the live loop: the wall clock, or a simulated one for tests and benchmarks.

A clock is two callables, ``now() -> s`` and ``sleep(s)``, the interface of
:class:`sim.realtime.Pacer`. :class:`SimClock` makes timing behaviour testable without
waiting: ``sleep`` advances its time at once, and a test charges computing time with
``advance`` (to provoke overruns).
"""

from __future__ import annotations

import time


class WallClock:
    """``time.perf_counter`` / ``time.sleep``."""

    def now(self) -> float:
        return time.perf_counter()

    def sleep(self, s: float) -> None:
        if s > 0:
            time.sleep(s)


class SimClock:
    """Simulated time: ``sleep`` returns at once, having advanced the time."""

    def __init__(self, t0_s: float = 0.0) -> None:
        self.t = float(t0_s)
        self.slept_s = 0.0

    def now(self) -> float:
        return self.t

    def sleep(self, s: float) -> None:
        if s > 0:
            self.t += s
            self.slept_s += s

    def advance(self, s: float) -> None:
        """Charge ``s`` seconds of work (the time passes without a sleep)."""
        self.t += float(s)
