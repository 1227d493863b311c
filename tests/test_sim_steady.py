"""Steady sailing vs the VPP, tow-and-release deceleration, convergence from rest."""

from __future__ import annotations

import math
from functools import lru_cache
from pathlib import Path

import numpy as np
import pytest
from yachtsim.forces.constants import DEG, KNOT
from yachtsim.sim.api import execute, setup_scenario
from yachtsim.sim.scenario import load_scenario, scenario_from_dict

ROOT = Path(__file__).resolve().parent.parent


def scn(data: dict, name: str = "t.toml"):
    base = {"boat": "boats/yd41.toml", "duration_s": 10.0, "dt_s": 0.05}
    base.update(data)
    return scenario_from_dict(base, ROOT / "scenarios" / name)


@lru_cache(maxsize=1)
def steady_run():
    s = scn({"duration_s": 60.0, "wind": {"tws_kn": 12.0},
             "initial": {"mode": "steady", "twa_deg": "beat", "sail_set": "main+jib"},
             "gates": {"speed_hold_pct": 0.5, "heel_hold_deg": 0.5}})
    return execute(setup_scenario(s))


def test_steady_state_holds_speed_and_heel_over_60s():
    r = steady_run()
    spd = r.records["speed_kn"][:, 0]
    heel = r.records["heel_deg"][:, 0]
    assert np.max(np.abs(spd / spd[0] - 1)) < 0.005
    assert np.max(np.abs(heel - heel[0])) < 0.5
    assert all(bool(v.all()) for v in r.gates.values())


def test_steady_state_is_close_to_vpp_balanced():
    info = steady_run().setup.info
    assert info.source == "vpp+refined"
    # the 6-DOF equilibrium (horizontal motion, heave/pitch trim, Munk moment) against the
    # VPP's 4-DOF balanced solution: documented difference (docs/sim.md) below 6 % in speed
    # and 2.5 deg in heel at 12 kn on the beat
    assert info.speed_ms[0] == pytest.approx(info.vpp_speed_ms[0], rel=0.06)
    assert abs(abs(info.heel_rad[0]) - info.vpp_heel_rad[0]) < 2.5 * DEG


def test_vpp_balanced_state_balances_the_simulator_forces():
    # the VPP's kinematics (w = 0, level trim, heading from the TWA): the simulator's surge,
    # sway and roll equations vanish at the VPP balanced solution (same force models, same
    # signs); the yaw and pitch balance differ by design (Munk moment, earth-vertical yaw axis
    # of the VPP, free pitch here), see docs/sim.md
    from yachtsim.forces.wind import WindField
    from yachtsim.sim.api import _vpp_steady_one, make_env, vpp_forces
    from yachtsim.sim.dynamics import DynOptions, build_dynamics

    boat = steady_run().setup.boat
    bf = vpp_forces(boat)
    # damping off: with w = 0 a heeled boat sliding sideways moves vertically (heave damping)
    d = build_dynamics(boat, DynOptions(heave_pitch=False, damping=False), aero=bf.aero,
                       hydro=bf.hydro)
    env = make_env(WindField(tws_ms=12 * KNOT), 1)
    tw = 40 * DEG
    vs = _vpp_steady_one(boat, 12 * KNOT, tw, 0)
    assert vs.converged
    x = np.zeros((1, 12))
    x[0, 2] = d.restoring.down0_m
    x[0, 3] = vs.phi_rad
    x[0, 5] = (-tw) % (2 * math.pi)
    x[0, 6] = vs.u_ms
    x[0, 7] = vs.v_ms
    act = {"rudder": np.array([vs.rudder_rad]), "tab": np.zeros(1), "flat": np.array([vs.flat]),
           "reef": np.array([vs.reef]), "crew": np.array([vs.crew]), "sheet": np.ones(1),
           "cant": np.zeros(1), "sail_set": np.array([vs.sail_set])}
    tau, _ = d.tau(0.0, x, act, env)
    w = d.restoring.weight_N
    assert abs(tau[0, 0]) < 2e-3 * w and abs(tau[0, 1]) < 2e-3 * w  # below 130 N
    assert abs(tau[0, 3]) < 2e-3 * w * 1.0  # below 130 N m against RM ~ 45 000 N m


@pytest.mark.slow
def test_released_from_rest_converges_to_steady_state():
    s = scn({"duration_s": 90.0, "wind": {"tws_kn": 12.0},
             "initial": {"mode": "rest", "twa_deg": 50.0, "sail_set": "main+jib"}})
    r = execute(setup_scenario(s))
    spd = r.records["speed_ms"][:, 0]
    target = r.setup.polar_speed_ms[0]  # the steady state at 50 deg
    assert np.isfinite(target) and target > 2.0
    assert spd[-1] == pytest.approx(target, rel=0.01)
    assert abs(r.records["twa_deg"][-1, 0] - 50.0) < 1.0


def test_tow_release_deceleration_matches_resistance_curve():
    from scipy.integrate import solve_ivp

    s = scn({"duration_s": 20.0, "dt_s": 0.05, "controller": "none",
             "wind": {"tws_kn": 0.0},
             "initial": {"mode": "explicit", "speed_kn": 6.0, "heading_deg": 0.0,
                         "sail_set": "none"}})
    setup = setup_scenario(s)
    r = execute(setup)
    d = setup.dyn
    env = setup.sim.env
    # resistance curve of the bare boat (hydro + windage in calm air), upright at rest trim
    us = np.linspace(0.05, 3.5, 60)
    x = np.zeros((us.size, 12))
    x[:, 2] = d.restoring.down0_m
    x[:, 6] = us
    act = {k: np.repeat(v[:1], us.size) for k, v in setup.sim.state.act.items()}
    from yachtsim.sim.dynamics import Env

    env_n = Env(env.wind, n=us.size, tws_scale=np.ones(us.size),
                twd_offset_rad=np.zeros(us.size), current_ned_ms=np.zeros((us.size, 3)))
    tau, _ = d.tau(0.0, x, act, env_n)
    res = tau[:, 0]
    m = d.mass.m_total[0, 0]
    sol = solve_ivp(lambda t, u: [np.interp(u[0], us, res) / m], (0, 20), [6 * KNOT],
                    t_eval=r.records["t_s"][:, 0], rtol=1e-9, atol=1e-9)
    u_sim = r.records["speed_ms"][:, 0]
    assert u_sim[-1] < 0.7 * 6 * KNOT  # it really decelerates (6 kn -> 3.9 kn in 20 s)
    assert np.max(np.abs(u_sim - sol.y[0])) < 0.01 * 6 * KNOT


def test_shipped_scenarios_load():
    names = sorted((ROOT / "scenarios").glob("*.toml")) + \
        sorted((ROOT / "scenarios" / "paper").glob("*.toml"))
    assert len(names) >= 9
    for p in names:
        load_scenario(p)
