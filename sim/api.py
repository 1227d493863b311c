"""Public Python API of the simulator (see ``docs/sim.md``): the names below, from the modules
that hold them.

``Simulation.from_scenario(path)`` / ``Simulation.from_parts(boat, state, wind, ...)``, then
``step(controls)``, ``run(duration)``, ``state``, ``observe()``, ``set_state(state)``.
:func:`run_scenario` runs a scenario file end to end and returns records, summary and gates.

Where each part lives: :mod:`~yachtsim.sim.simulation` (the stepping simulation),
:mod:`~yachtsim.sim.environment` (wind field and environment), :mod:`~yachtsim.sim.from_vpp`
(VPP force wrapper, steady states, beat angle, trim tables), :mod:`~yachtsim.sim.steady_start`
(a steady initial state), :mod:`~yachtsim.sim.scenario_setup` (a scenario set up, and the
``Simulation`` constructors), :mod:`~yachtsim.sim.scenario_run` (a scenario run to its end).
"""

from __future__ import annotations

from yachtsim.sim.dynamics import build_dynamics
from yachtsim.sim.environment import make_env, wind_from_section
from yachtsim.sim.from_vpp import (  # noqa: F401 - the per-process cache (sweeps bound it)
    _VPP_CACHE,
    TRIM_TWA_DEG,
    TRIM_TWS_KN,
    beat_angle,
    trim_table_for,
    vpp_forces,
)
from yachtsim.sim.scenario import load_scenario
from yachtsim.sim.scenario_run import ScenarioRun, execute, run_scenario
from yachtsim.sim.scenario_setup import ScenarioSetup, log_every, setup_scenario
from yachtsim.sim.simulation import Controls, Recorder, Simulation
from yachtsim.sim.state import BoatState
from yachtsim.sim.steady_start import SteadyInfo, steady_state

__all__ = ["BoatState", "Controls", "Recorder", "ScenarioRun", "ScenarioSetup", "Simulation",
           "SteadyInfo", "TRIM_TWA_DEG", "TRIM_TWS_KN", "beat_angle", "build_dynamics",
           "execute", "load_scenario", "log_every", "make_env", "run_scenario",
           "setup_scenario", "steady_state", "trim_table_for", "vpp_forces",
           "wind_from_section"]
