"""Running a prepared scenario to its end (:func:`execute`), then its gates and summary
(:mod:`yachtsim.sim.gates`); :func:`run_scenario` sets up and runs a scenario file."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray
from yachtsim.forces.errors import UserError
from yachtsim.sim.scenario import Scenario
from yachtsim.sim.scenario_setup import ScenarioSetup, log_every, setup_scenario

__all__ = ["ScenarioRun", "execute", "run_scenario"]


@dataclass
class ScenarioRun:
    setup: ScenarioSetup
    records: dict[str, NDArray]
    summary: dict[str, Any]
    gates: dict[str, Any]  # name -> per-member bool arrays
    pacing: dict[str, Any]
    gate_values: dict[str, dict[str, Any]] = field(default_factory=dict)
    """name -> {"value", "limit", "passed", "kind"} (:func:`sim.gates.gate_results`)."""


def run_scenario(scn: Scenario | str, *, dt_s: float | None = None,
                 controller: str | None = None, realtime: float | None = None,
                 on_sample=None, progress=None, n: int | None = None) -> ScenarioRun:
    """Run a scenario to its end; ``on_sample(sim)`` is called at every recorded sample."""
    setup = setup_scenario(scn, dt_s=dt_s, controller=controller, n=n)
    return execute(setup, realtime=realtime, on_sample=on_sample, progress=progress)


def execute(setup: ScenarioSetup, *, realtime: float | None = None, on_sample=None,
            progress=None) -> ScenarioRun:
    """Step a prepared scenario to its duration, then evaluate gates and the summary."""
    from yachtsim.sim.gates import evaluate_gates, gate_results, summarise
    from yachtsim.sim.realtime import Pacer

    sim = setup.sim
    steps = int(round(setup.scenario.duration_s / sim.dt_s))
    pacer = Pacer(sim.dt_s, realtime) if realtime else None
    sim.record()
    # the log follows [outputs] rate_hz; the summary and gates come from the simulation's own
    # recorder (at least 10 Hz), whatever the log rate
    every = log_every(float(setup.scenario.section("outputs").get("rate_hz", 10.0)), sim.dt_s)
    i = 0
    while i < steps:
        if on_sample is not None and i % every == 0:
            on_sample(sim)
        # paced: one step at a time; else up to the next log sample and the next 50th step
        # (the divergence check and the progress) in one compiled call
        m = 1 if pacer is not None else min(steps - i, 50 - i % 50,
                                            every - i % every if on_sample is not None else 50)
        try:
            sim.advance(m)
            ok = bool(np.isfinite(sim.state.nu).all())
        except (OverflowError, FloatingPointError, ValueError):
            ok = False
        if not ok:
            raise UserError(f"{setup.scenario.path}: dt_s = {sim.dt_s:g}: the simulation "
                            f"diverged at t = {sim.t_s:.2f} s; use a smaller step (default "
                            "0.02 s) or check the scenario's boat and manoeuvres")
        if pacer is not None:
            pacer.wait(i + 1)
        if progress is not None and i % 50 == 0:
            progress(i, steps)
        i += m
    sim.record(False)
    sim.recorder.rows.append(sim.observe_arrays())
    if on_sample is not None:
        on_sample(sim)
    rec = sim.recorder.arrays()
    values = gate_results(setup, rec)
    gates = evaluate_gates(setup, rec, values)
    summary = summarise(setup, rec)
    pacing = pacer.report() if pacer is not None else {"realtime_target": None}
    return ScenarioRun(setup=setup, records=rec, summary=summary, gates=gates, pacing=pacing,
                       gate_values=values)
