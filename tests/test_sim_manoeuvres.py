"""Gybe, current, prescribed rudder from a recorded log, ensembles, real-time pacing."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
from yachtsim.forces.constants import KNOT
from yachtsim.sim.api import execute, setup_scenario
from yachtsim.sim.ensemble import run_ensemble
from yachtsim.sim.scenario import scenario_from_dict

from yachtsim.cli.main import main

ROOT = Path(__file__).resolve().parent.parent


def scn(data: dict):
    base = {"boat": "boats/yd41.toml", "duration_s": 10.0, "dt_s": 0.05}
    base.update(data)
    return scenario_from_dict(base, ROOT / "scenarios" / "t.toml")


@pytest.mark.slow
def test_gybe_goes_through_dead_downwind():
    r = execute(setup_scenario(scn({
        "duration_s": 25.0, "wind": {"tws_kn": 12.0},
        "initial": {"twa_deg": "run", "sail_set": "main+asym"},
        "manoeuvres": [{"type": "gybe", "t_s": 3.0}]})))
    twa = r.records["twa_deg"][:, 0]
    assert twa[0] > 140 and twa[-1] < -140
    assert np.all(np.abs(twa) > 120)  # never near head to wind
    assert r.records["speed_kn"][:, 0].min() > 0.7 * r.records["speed_kn"][0, 0]
    # the sails cross over in a few seconds, flogging: a gybe costs 0.2-1 boat lengths
    # (0.1 with the sails switching sides at once, before)
    assert 0.2 < r.summary["distance_lost_boat_lengths"][0] < 1.0


def test_boat_at_rest_in_the_water_drifts_with_the_current():
    r = execute(setup_scenario(scn({
        "controller": "none", "wind": {"tws_kn": 0.0},
        "current": {"speed_kn": 1.0, "toward_deg": 90.0},
        "initial": {"mode": "explicit", "speed_kn": 0.0, "heading_deg": 0.0,
                    "sail_set": "none"}})))
    # at rest relative to the water: it moves east with the current and stays (nearly) at zero
    # speed through the water; only the windage of the hull moving through the calm air acts
    # (it rolls the boat a little, and the roll couples into sway: a few per cent)
    assert np.allclose(r.records["ve_ms"][:, 0], 1.0 * KNOT, rtol=0.06)
    assert np.allclose(r.records["vn_ms"][:, 0], 0.0, atol=0.02)
    assert r.records["speed_ms"][:, 0].max() < 0.04
    assert r.records["east_m"][-1, 0] == pytest.approx(10.0 * KNOT, rel=0.04)


def test_prescribed_rudder_from_a_csv_log(tmp_path):
    log = tmp_path / "rudder.csv"
    log.write_text("t_s,rudder_deg\n0,7\n2,7\n3,-10\n10,-10\n")
    p = tmp_path / "s.toml"
    p.write_text(f'boat = "{ROOT / "scenarios/boats/yd41.toml"}"\nduration_s = 8.0\n'
                 'dt_s = 0.05\ncontroller = "prescribed"\n[wind]\ntws_kn = 12.0\n'
                 '[initial]\ntwa_deg = 40.0\nsail_set = "main+jib"\n'
                 f'[prescribed]\nlog = "{log.name}"\n')
    from yachtsim.sim.scenario import load_scenario

    r = execute(setup_scenario(load_scenario(p)))
    t = r.records["t_s"][:, 0]
    rud = r.records["rudder_deg"][:, 0]
    assert rud[np.searchsorted(t, 7.0)] == pytest.approx(-10.0, abs=0.2)  # rate-limited to it
    assert r.records["twa_deg"][-1, 0] > 40.0  # bore away (negative rudder on stbd tack)


@pytest.mark.slow
def test_ensemble_members_differ_and_report_per_member():
    e = run_ensemble(scn({
        "duration_s": 20.0, "wind": {"tws_kn": 12.0},
        "initial": {"twa_deg": "beat", "sail_set": "main+jib"},
        "manoeuvres": [{"type": "tack", "t_s": 3.0}],
        "ensemble": {"members": 6, "seed": 3, "time_spread_s": [0.0, 4.0],
                     "turn_rate_deg_s": [6.0, 14.0], "tws_sd_pct": 5.0},
        "gates": {"head_to_wind": True}}))
    assert len(e.members) == 6
    lost = [m["distance_lost_m"] for m in e.members]
    assert len(set(np.round(lost, 6))) == 6
    assert all(m["gates"]["head_to_wind"] for m in e.members)
    assert e.run.records["speed_kn"].shape[1] == 6
    assert e.boat_seconds_per_s > 0


def test_cli_realtime_pacing_and_ensemble_json(tmp_path, capsys):
    p = tmp_path / "rt.toml"
    p.write_text('boat = "boats/yd41.toml"\nduration_s = 2.0\ndt_s = 0.05\n[wind]\n'
                 'tws_kn = 12.0\n[initial]\ntwa_deg = 45.0\nsail_set = "main+jib"\n'
                 '[ensemble]\nmembers = 3\n[gates]\nspeed_hold_pct = 2.0\n')
    rc = main(["run", str(p), "--realtime", "10", "--json", "--no-log"])
    obj = json.loads(capsys.readouterr().out)
    assert rc == 0
    assert obj["members"] == 3 and obj["gates"] == {"speed_hold_pct": True}
    assert obj["pacing"]["realtime_target"] == 10.0
    assert obj["pacing"]["overruns"] >= 0
    assert len(obj["per_member"]["distance_lost_m"]) == 3
    gv = obj["gate_values"]["speed_hold_pct"]
    assert gv["passed"] is True and gv["limit"] == 2.0 and 0 <= gv["member"] < 3
    assert gv["value"] == pytest.approx(max(obj["per_member"]["gate_values"]["speed_hold_pct"]
                                            ["value"]))
    assert len(obj["per_member"]["gate_values"]["speed_hold_pct"]["passed"]) == 3


def test_ensemble_members_vary_rudder_rate_and_autopilot_gains():
    """[ensemble] rudder_rate_deg_s, kp, ki, kd: one value per member (uniform in [lo, hi],
    seeded); each member's rudder never moves faster than its own rate."""
    s = scn({"duration_s": 6.0, "dt_s": 0.05, "wind": {"tws_kn": 12.0},
             "initial": {"twa_deg": "beat", "sail_set": "main+jib"},
             "manoeuvres": [{"type": "tack", "t_s": 1.0}],
             "ensemble": {"members": 3, "seed": 4, "rudder_rate_deg_s": [3.0, 12.0],
                          "kp": [0.5, 3.0], "ki": [0.0, 0.3], "kd": [1.0, 3.0]}})
    setup = setup_scenario(s)
    g = setup.sim.autopilot.g
    rate = setup.sim.specs["rudder"].rate
    assert np.shape(g.kp) == (3,) and np.shape(g.kd) == (3,) and np.shape(rate) == (3,)
    assert len(set(np.round(np.degrees(rate), 6))) == 3
    assert np.all((np.degrees(rate) >= 3.0) & (np.degrees(rate) <= 12.0))
    assert np.all((np.asarray(g.kp) >= 0.5) & (np.asarray(g.kp) <= 3.0))
    r = execute(setup)
    rud = r.records["rudder_deg"]
    dt = np.diff(r.records["t_s"][:, 0])[:, None]
    slew = np.max(np.abs(np.diff(rud, axis=0)) / dt, axis=0)
    assert np.all(slew <= np.degrees(rate) + 1e-6)
    assert np.all(slew > 0.9 * np.degrees(rate))  # the tack needs the full rate
    with pytest.raises(Exception, match="ensemble.kp"):
        scn({"ensemble": {"members": 2, "kp": [2.0, 1.0]}})


def test_rudder_authority_of_the_shipped_boats():
    """yaw_accel_per_v2 = sum(1/2 rho (k V)^2 A CL_max l) / (I_zz + N_rdot) per V^2: the
    YD-41's rudder gives 5.5 deg/s^2 of yaw acceleration at 2.85 m/s (its speed after a tack
    in 12 kn), the 720 kg sportboat ten times as much."""
    from yachtsim.forces.boat import load_boat
    from yachtsim.sim.api import vpp_forces
    from yachtsim.sim.autopilot import rudder_authority
    from yachtsim.sim.dynamics import build_dynamics

    out = {}
    for name in ("yd41", "sportboat"):
        b = load_boat(ROOT / "scenarios" / "boats" / f"{name}.toml")
        bf = vpp_forces(b)
        d = build_dynamics(b, aero=bf.aero, hydro=bf.hydro)
        out[name] = rudder_authority(d)
        hm = d.hydro_model
        i = hm.foil_rudder_idx[0]
        lever = hm.foil_root_m[i, 0] + hm.foil_cp_x_m[i] - d.mass.x_cg_m
        # by hand: CL_max of the full-range curve is below the attached-flow slope x stall angle
        hand = float(hm.foil_qcoef[i]) * hm.foil_slope[i] * hm.foil_stall[i] * lever \
            / d.mass.m_total[5, 5]
        assert 0.4 * hand < out[name] < hand
    assert math.degrees(out["yd41"] * 2.85**2) == pytest.approx(5.5, abs=0.2)
    assert out["sportboat"] > 5 * out["yd41"]


@pytest.mark.slow
@pytest.mark.parametrize("kind", ["tack", "gybe"])
def test_orc40_turns_at_6kn_within_the_autopilot_goals(kind):
    """The autopilot's goals (overshoot under 3 deg, settled within 10 s) at the low end of
    their 6-20 kn range, on the boat that missed them: before the reference governor and the
    turn acceleration scheduled on the rudder's authority the ORC-40 overshot its 6 kn tack by
    5.3 deg and its gybe by 3.6 deg (the reference braked at 6 deg/s^2, twice what the rudder
    gives at the 2 m/s after the turn)."""
    from yachtsim.sim.manoeuvre_table import manoeuvre_table

    rec = manoeuvre_table(ROOT / "scenarios" / "boats" / "orc40.toml", [6.0], (kind,))[0]
    assert rec["overshoot_deg"] < 3.0
    assert rec["settle_s"] < 10.0
    assert rec["heading_change_s"] < 15.0  # and it still turns
