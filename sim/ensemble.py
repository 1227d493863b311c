"""Ensembles: N variants of a scenario stepped as one batch (leading axis), per-member results.

The members share the boat and the wind field; each has its own initial state and controls.
Variations come from the scenario's ``[ensemble]`` table (seeded, reproducible):

* ``members`` N; ``seed``;
* ``time_spread_s = [lo, hi]``: uniform offset added to every manoeuvre time of a member;
* ``turn_rate_deg_s = [lo, hi]``: uniform autopilot turn rate per member;
* ``tws_sd_pct``, ``twd_sd_deg``: normal spread of the wind each member sees (scale/offset);
* ``twa_sd_deg``: normal spread of the initial TWA (each member starts at its own steady state).

No Python loop runs over members: the dynamics, force models, controllers and manoeuvre
events are all vectorised over the batch.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Any

import numpy as np
from yachtsim.sim.api import ScenarioRun, execute, setup_scenario
from yachtsim.sim.gates import member_gate_values
from yachtsim.sim.scenario import Scenario


@dataclass
class EnsembleResult:
    run: ScenarioRun
    members: list[dict[str, Any]]
    wall_s: float

    @property
    def boat_seconds_per_s(self) -> float:
        s = self.run.setup
        return s.sim.n * s.scenario.duration_s / self.wall_s


def run_ensemble(scn: Scenario | str, members: int | None = None, *, dt_s: float | None = None,
                 progress=None) -> EnsembleResult:
    """Run all members; returns the batched run and one summary dict per member."""
    setup = setup_scenario(scn, dt_s=dt_s, n=members)
    t0 = time.perf_counter()
    run = execute(setup, progress=progress)
    wall = time.perf_counter() - t0
    out: list[dict[str, Any]] = []
    for i in range(setup.sim.n):
        row = {k: (float(np.asarray(v)[i]) if isinstance(v, np.ndarray) else v)
               for k, v in run.summary.items()}
        row["gates"] = {k: bool(np.asarray(v)[i]) for k, v in run.gates.items()}
        row["gate_values"] = member_gate_values(run.gate_values, i)
        row["member"] = i
        out.append(row)
    return EnsembleResult(run=run, members=out, wall_s=wall)
