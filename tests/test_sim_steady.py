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


@lru_cache(maxsize=1)
def _yd41_dyn():
    from yachtsim.forces.boat import load_boat
    from yachtsim.sim.api import vpp_forces
    from yachtsim.sim.dynamics import build_dynamics

    boat = load_boat(ROOT / "scenarios" / "boats" / "yd41.toml")
    bf = vpp_forces(boat)
    return boat, build_dynamics(boat, aero=bf.aero, hydro=bf.hydro)


@pytest.mark.slow
@pytest.mark.parametrize("tws_kn", [6.0, 12.0, 20.0, 25.0])
@pytest.mark.parametrize("twa", ["beat", 90.0])
def test_steady_state_equals_the_balanced_vpp(tws_kn, twa):
    """The simulator's own 6-DOF equilibrium (free heave and pitch, horizontal motion) at the
    VPP's heading TWA and trim against the VPP's balanced solution: within 0.5 % speed,
    0.5 deg heel and 1 deg rudder. Before the fixes of issue 13 the Kirchhoff Munk term with
    the heave added mass, the restoring's false yaw moment and the VPP's vertical motion made
    it 37 deg of heel against 30 at 20 kn."""
    from yachtsim.forces.wind import WindField
    from yachtsim.sim.api import beat_angle, make_env, steady_state

    boat, dyn = _yd41_dyn()
    env = make_env(WindField(tws_ms=tws_kn * KNOT), 1)
    a = beat_angle(boat, tws_kn * KNOT, False, 0) if twa == "beat" else twa * DEG
    st, info = steady_state(dyn, env, a, sail_set=0)
    assert info.source == "vpp+refined" and info.converged[0]
    assert info.speed_ms[0] == pytest.approx(info.vpp_speed_ms[0], rel=0.005)
    assert abs(abs(info.heel_rad[0]) - info.vpp_heel_rad[0]) < 0.5 * DEG
    from yachtsim.sim.from_vpp import _vpp_steady_one

    vs = _vpp_steady_one(boat, tws_kn * KNOT, float(a), 0)
    assert abs(info.rudder_rad[0] - vs.rudder_rad) < 1.0 * DEG


@lru_cache(maxsize=4)
def _dyn_of(name: str):
    from yachtsim.forces.boat import load_boat
    from yachtsim.sim.api import vpp_forces
    from yachtsim.sim.dynamics import build_dynamics

    boat = load_boat(ROOT / "scenarios" / "boats" / f"{name}.toml")
    bf = vpp_forces(boat)
    return boat, build_dynamics(boat, aero=bf.aero, hydro=bf.hydro)


@pytest.mark.slow
@pytest.mark.parametrize("boat_name", ["yd41", "orc40"])
@pytest.mark.parametrize("tws_kn", [12.0, 16.0])
def test_weather_helm_upwind(tws_kn, boat_name):
    """Real yachts carry 1-5 deg of weather helm upwind. On starboard tack weather helm is a
    negative rudder angle (the rudder turns the bow to port, away from the wind it wants to
    round up into). It comes from heel (the heeled canoe body's Munk moment,
    forces.hydro.added_mass, and the drive offset to leeward); without the Munk moment the
    YD-41 had 4.6 deg of lee helm at 12 kn. The ORC-40 had +5.2 / +0.7 deg (lee) at 12 / 16 kn
    with the default mast and keel positions (sail-plan lead 25.8 % LWL, beyond any real
    yacht's); its boat file now places the mast for its near-plumb stem and the fin so that
    the bulb is centred on the LCB (lead 14.0 %): -1.7 / -4.8 deg."""
    from yachtsim.forces.wind import WindField
    from yachtsim.sim.api import beat_angle, make_env, steady_state

    boat, dyn = _dyn_of(boat_name)
    env = make_env(WindField(tws_ms=tws_kn * KNOT), 1)
    _, info = steady_state(dyn, env, beat_angle(boat, tws_kn * KNOT, False, 0), sail_set=0)
    assert info.converged[0]
    helm = -info.rudder_rad[0] / DEG
    assert 1.0 < helm < 8.0


def test_yaw_balance_adds_up_and_names_the_unloaded_rudder():
    """sim.balance.yaw_balance: the sources add up to the total yaw moment about the vertical
    (zero in the steady state; the function itself raises when they do not); at the
    rudder's zero-load angle the rudder's share vanishes, and off the steady state the total
    is the rudder's change. Sportboat, 8 kn beat: sailed flat, its rudder is almost unloaded
    and sits on the local flow (leeway less the keel's downwash), to leeward of the
    centreline: the lee helm of docs/sim.md "Helm"."""
    from yachtsim.forces.wind import WindField
    from yachtsim.sim.api import beat_angle, make_env, steady_state
    from yachtsim.sim.balance import COMPONENTS, geometric_lead, yaw_balance

    boat, dyn = _dyn_of("sportboat")
    env = make_env(WindField(tws_ms=8 * KNOT), 1)
    st, info = steady_state(dyn, env, beat_angle(boat, 8 * KNOT, False, 0), sail_set=0)
    b = yaw_balance(dyn, st, env)[0]
    assert abs(b["total"]) < 1.0
    assert abs(sum(b[k] for k in COMPONENTS) - b["total"]) < 1e-6 * 1e3
    assert b["rudder_deg"] - b["rudder_zero_load_deg"] == pytest.approx(b["rudder_load_deg"])
    assert 0.0 < b["rudder_zero_load_deg"] < b["leeway_deg"]  # the downwash takes a part
    assert abs(b["rudder_load_deg"]) < 1.5 and abs(b["heel_deg"]) < 2.0
    # the same state with the rudder at its zero-load angle: the rudder's share vanishes
    st.act["rudder"] = np.array([b["rudder_zero_load_deg"] * DEG])
    b0 = yaw_balance(dyn, st, env)[0]
    assert abs(b0["rudder"]) < 0.05 * abs(b["rudder"] - b0["rudder"])  # (its drag is left)
    # a rudder angle changes the rudder's share only
    assert abs(b0["total"] - (b["total"] - b["rudder"] + b0["rudder"])) < 1e-6 * abs(b["keel"])
    lead = geometric_lead(dyn)
    assert lead["ce_x_m"] < lead["clr_x_m"]  # the sail plan leads the lateral plane
    assert abs(lead["lead_keel_cp_pct_lwl"]) < 2.0  # sail CE over the keel's quarter chord


def test_vpp_balanced_state_balances_the_simulator_forces():
    # the VPP's balanced state (level trim, heading from the TWA, horizontal motion: its v is
    # the horizontal sway velocity) put into the simulator's forces: surge, sway, roll and the
    # yaw moment about the VERTICAL vanish (same force models, the same ORC righting moment,
    # the same Munk couple). Before, the restoring's pitch moment about the body y axis left
    # a false yaw moment of 12.7 kN m at this heel and the VPP moved the boat vertically.
    from yachtsim.forces.wind import WindField
    from yachtsim.sim.dynamics import DynOptions, build_dynamics
    from yachtsim.sim.environment import make_env
    from yachtsim.sim.from_vpp import _vpp_steady_one, vpp_forces

    boat = steady_run().setup.boat
    bf = vpp_forces(boat)
    d = build_dynamics(boat, DynOptions(heave_pitch=False), aero=bf.aero, hydro=bf.hydro)
    env = make_env(WindField(tws_ms=12 * KNOT), 1)
    tw = 40 * DEG
    vs = _vpp_steady_one(boat, 12 * KNOT, tw, 0)
    assert vs.converged
    x = np.zeros((1, 12))
    x[0, 2] = d.restoring.down0_m
    x[0, 3] = vs.phi_rad
    x[0, 5] = (-tw) % (2 * math.pi)
    x[0, 6] = vs.u_ms
    x[0, 7] = math.cos(vs.phi_rad) * vs.v_ms
    x[0, 8] = -math.sin(vs.phi_rad) * vs.v_ms
    act = {"rudder": np.array([vs.rudder_rad]), "tab": np.zeros(1), "flat": np.array([vs.flat]),
           "reef": np.array([vs.reef]), "crew": np.array([vs.crew]), "sheet": np.ones(1),
           "cant": np.zeros(1), "sail_set": np.array([vs.sail_set])}
    tau, _ = d.tau(0.0, x, act, env)
    w = d.restoring.weight_N
    sf, cf = math.sin(vs.phi_rad), math.cos(vs.phi_rad)
    assert abs(tau[0, 0]) < 1e-3 * w  # surge, below 64 N
    assert abs(cf * tau[0, 1] - sf * tau[0, 2]) < 1e-3 * w  # horizontal sway force
    assert abs(tau[0, 3]) < 1e-3 * w * 1.0  # roll, below 64 N m against RM ~ 45 000 N m
    assert abs(sf * tau[0, 4] + cf * tau[0, 5]) < 1e-3 * w  # yaw about the vertical


def test_restoring_has_no_moment_about_the_vertical():
    """A heeled, trimmed boat at rest: the hydrostatic forces are vertical, so their moment is
    horizontal (Fossen's g(eta) for a floating body). Before the fix the pitch moment acted
    about the body y axis: heeled 20 deg and trimmed 1.5 deg it left 20.4 kN m about the
    vertical (the old formula: cos(theta) sin(phi) M_y)."""
    from yachtsim.sim.restoring import restoring_tau

    d = steady_run().setup.dyn
    rs = d.restoring
    for phi, th in ((-20.0, -1.5), (25.0, 2.0), (-8.0, 0.5)):
        eta = np.array([[0.0, 0.0, rs.down0_m + 0.02, phi * DEG, th * DEG, 1.0]])
        g = restoring_tau(rs, eta, crew=0.5, speed_ms=3.0)[0]
        p, t = phi * DEG, th * DEG
        e_down = np.array([-math.sin(t), math.cos(t) * math.sin(p), math.cos(t) * math.cos(p)])
        assert abs(g[3:6] @ e_down) < 1e-9 * rs.weight_N
        assert abs(g[4]) > 1e3  # there is a pitch moment to leave a yaw part
        # the force is vertical too: no horizontal component
        assert np.allclose(np.cross(g[0:3], e_down), 0.0, atol=1e-9 * rs.weight_N)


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


def test_no_sails_no_hiking():
    """Paper test 1 (towed, released, no sails): the crew stays on the centreline and the boat
    upright (it heeled 5.9 deg to windward with the crew on the rail before)."""
    s = scn({"duration_s": 10.0, "controller": "none", "wind": {"tws_kn": 11.0, "twd_deg": 90.0},
             "initial": {"mode": "explicit", "speed_kn": 7.0, "heading_deg": 0.0,
                         "sail_set": "none"}})
    rec = execute(setup_scenario(s)).records
    assert np.max(np.abs(rec["crew"])) < 1e-9
    assert np.max(np.abs(rec["heel_deg"])) < 1.0


@pytest.mark.slow
def test_paper_test_3_stops_near_head_to_wind():
    """Binns et al. test 3 (luff head to wind, sheets eased): the autopilot knows about
    sternway, so the boat stops near head to wind (it held -30 deg of rudder going backwards
    and swung through 180 deg before)."""
    r = execute(setup_scenario(str(ROOT / "scenarios" / "paper" / "3-luff-head-to-wind.toml"),
                               dt_s=0.05))
    twa = r.records["twa_deg"][:, 0]
    assert abs(twa[-1]) < 15.0
    hd = np.unwrap(np.radians(r.records["heading_deg"][:, 0]))
    assert abs(np.degrees(hd[-1] - hd[0])) < 60.0
    assert r.records["speed_kn"][:, 0].min() > -2.0  # drifts astern slowly, if at all
    assert all(bool(v.all()) for v in r.gates.values()), r.gates


@pytest.mark.slow
def test_beat_is_the_vmg_optimum_of_the_simulated_model():
    """"beat" resolves to the VMG optimum of the model the simulator integrates (the VPP's
    balanced mode, a heading TWA): the simulator's own steady VMG (along the water track) is
    no better 3 deg either side. No angle is hard-coded: it follows the model."""
    from yachtsim.forces.wind import WindField
    from yachtsim.sim.api import beat_angle, make_env, steady_state

    boat, dyn = _yd41_dyn()
    env = make_env(WindField(tws_ms=12 * KNOT), 1)
    beat = beat_angle(boat, 12 * KNOT, False, 0)
    vmg = {}
    for d in (-3.0, 0.0, 3.0):
        st, info = steady_state(dyn, env, beat + d * DEG, sail_set=0)
        lee = math.atan2(-st.nu[0, 1] / math.cos(st.eta[0, 3]), st.nu[0, 0])
        vmg[d] = info.speed_ms[0] * math.cos(beat + d * DEG + lee)
    assert vmg[0.0] >= vmg[-3.0] and vmg[0.0] >= vmg[3.0]
