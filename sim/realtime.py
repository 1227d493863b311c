"""Real-time pacing against absolute deadlines (sim time is separate from wall time).

Step ``k`` is due at ``t0_wall + k dt / factor``. After each step the pacer sleeps until the
deadline of the next one; a step that finishes after its deadline is an *overrun* (counted,
with the worst lateness). The schedule is never shifted by an overrun, so a late step is
followed by steps that run immediately until the simulation is back on time; when it is more
than ``resync_s`` behind (a stall, e.g. the machine was suspended) the schedule is re-anchored
and the event counted as a resync.
"""

from __future__ import annotations

import time


class Pacer:
    def __init__(self, dt_s: float, factor: float = 1.0, resync_s: float = 1.0,
                 clock=time.perf_counter, sleep=time.sleep) -> None:
        if factor <= 0:
            raise ValueError("realtime factor must be positive")
        self.dt_wall = dt_s / factor
        self.factor = factor
        self.clock = clock
        self.sleep = sleep
        self.t0 = clock()
        self.k0 = 0
        self.overruns = 0
        self.resyncs = 0
        self.max_late_s = 0.0
        self.steps = 0
        self.resync_s = resync_s

    def wait(self, k: int) -> None:
        """Called after step ``k`` (1-based count of completed steps)."""
        self.steps = k
        deadline = self.t0 + (k - self.k0) * self.dt_wall
        now = self.clock()
        late = now - deadline
        if late > 0:
            self.overruns += 1
            self.max_late_s = max(self.max_late_s, late)
            if late > self.resync_s:
                self.resyncs += 1
                self.t0, self.k0 = now, k
            return
        self.sleep(-late)

    def shift(self, wall_s: float) -> None:
        """Move the schedule by ``wall_s`` (> 0: later deadlines, the loop waits; < 0: earlier,
        it catches up), e.g. to follow another process's clock."""
        self.t0 += float(wall_s)

    def report(self) -> dict[str, float | int]:
        wall = self.clock() - self.t0 + self.k0 * self.dt_wall
        sim_s = self.steps * self.dt_wall * self.factor
        return {"realtime_target": self.factor, "overruns": self.overruns,
                "resyncs": self.resyncs, "max_late_s": round(self.max_late_s, 6),
                "realtime_factor": sim_s / wall if wall > 0 else None}
