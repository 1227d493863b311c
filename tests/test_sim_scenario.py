"""Scenario-file validation, actuators, autopilot and real-time pacing (no force models)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from yachtsim.forces.constants import DEG
from yachtsim.forces.errors import UserError
from yachtsim.sim.actuators import ActuatorSpec, advance
from yachtsim.sim.autopilot import Autopilot, AutopilotGains
from yachtsim.sim.realtime import Pacer
from yachtsim.sim.scenario import scenario_from_dict, validate

ROOT = Path(__file__).resolve().parent.parent


def test_unknown_keys_and_bad_values_one_line_each():
    data = {"boat": "boats/yd41.toml", "duration_s": -1.0, "dt": 0.02,
            "wind": {"tws_kn": "twelve", "twd": 10},
            "initial": {"mode": "drifting"},
            "manoeuvres": [{"type": "tak", "t_s": 3}, {"type": "tack", "t_s": 5, "rate": 2}],
            "gates": {"tack_within": 10}}
    probs = validate(data, "x.toml")
    text = "\n".join(probs)
    assert "x.toml: duration_s = -1.0: must be greater than 0" in text
    assert "x.toml: dt = 0.02: unknown key (did you mean 'dt_s'?)" in text
    assert "x.toml: wind.tws_kn = 'twelve': must be a number" in text
    assert "wind.twd = 10: unknown key (did you mean 'twd_deg'?)" in text
    assert "initial.mode = 'drifting': allowed: 'steady', 'explicit', 'rest'" in text
    assert "manoeuvres[0].type = 'tak': allowed:" in text
    assert "manoeuvres[1].rate = 2: unknown key" in text
    assert "gates.tack_within = 10: unknown key (did you mean 'tack_within_s'?)" in text
    assert len(probs) == 8
    assert all("\n" not in p for p in probs)


def test_missing_required_and_cross_checks():
    probs = validate({"controller": "prescribed", "gates": {"speed_recovered_pct": 95}}, "y")
    text = "\n".join(probs)
    assert "y: boat is missing" in text
    assert "y: duration_s is missing" in text
    assert "prescribed is missing" in text
    assert "speed_recovered_within_s" in text


def test_scenario_from_dict_raises_user_error_and_finds_package_boat(tmp_path):
    with pytest.raises(UserError) as e:
        scenario_from_dict({"boat": "nope.toml", "duration_s": 1}, tmp_path / "s.toml")
    assert "no such boat file" in str(e.value)
    s = scenario_from_dict({"boat": "boats/yd41.toml", "duration_s": 1}, tmp_path / "s.toml")
    assert s.boat_path.exists()  # found in the package's scenarios/ folder


def test_actuator_rate_limit_and_lag():
    spec = {"rudder": ActuatorSpec(-0.6, 0.6, 0.1, 0.0)}
    a = {"rudder": np.zeros(1)}
    for _ in range(10):
        a = advance(spec, a, {"rudder": np.array([1.0])}, 0.1)
    assert a["rudder"][0] == pytest.approx(0.1)  # 10 steps x 0.1 rad/s x 0.1 s
    for _ in range(100):
        a = advance(spec, a, {"rudder": np.array([1.0])}, 0.1)
    assert a["rudder"][0] == pytest.approx(0.6)  # clipped at the stop
    spec = {"flat": ActuatorSpec(0.0, 1.0, 100.0, 1.0)}
    a = advance(spec, {"flat": np.zeros(1)}, {"flat": np.ones(1)}, 1.0)
    assert a["flat"][0] == pytest.approx(1 - np.exp(-1.0))  # exact first-order lag


def test_autopilot_tack_reference_goes_through_head_to_wind_and_antiwindup():
    ap = Autopilot(1, AutopilotGains(turn_rate_deg_s=10.0, turn_accel_deg_s2=5.0), "twa")
    ap.reset(np.array([0.7]), np.array([0.0]))
    ap.set_target(np.array([True]), np.array([-0.7]))
    refs = []
    psi = 0.0  # a boat that follows the reference one step late (TWA = TWD - psi)
    for _ in range(400):
        ap.command(0.05, np.array([psi]), np.array([0.0]), np.array([0.7]), np.array([3.0]))
        refs.append(ap.ref[0])
        psi = 0.7 - ap.ref[0]
    refs = np.array(refs)
    assert np.all(np.diff(refs) <= 1e-12)  # monotone from +0.7 to -0.7 through 0
    assert refs[-1] == pytest.approx(-0.7)
    assert np.max(np.abs(np.diff(refs))) <= 10 * DEG * 0.05 + 1e-12
    # saturated command: the integral (kept as a rudder angle) stays within the rudder range
    assert abs(ap.bias[0]) <= ap.g.max_rudder_rad + 1e-12


def test_autopilot_reference_waits_for_the_boat_and_brakes_within_the_rudder_authority():
    """The reference governor: while turning, the reference leads the boat by at most
    REF_LEAD_MAX_RAD (a boat that does not turn holds it back), so it brakes on the target from
    where the boat is; and its turn acceleration is scheduled on the signed speed: at most
    what the rudder gives at that speed (yaw_accel_per_v2 V^2), the configured value at
    most, a floor near rest. Before, the reference ran on at 6 deg/s^2 whatever the boat did
    and the ORC-40's tack at 6 kn overshot by 5.3 deg (test below)."""
    from yachtsim.sim.autopilot import REF_LEAD_MAX_RAD, TURN_ACCEL_MIN_DEG_S2, turn_accel_rad_s2

    ap = Autopilot(1, AutopilotGains(turn_rate_deg_s=10.0, turn_accel_deg_s2=5.0), "twa")
    ap.reset(np.array([0.7]), np.array([0.0]))
    ap.set_target(np.array([True]), np.array([-0.7]))
    for _ in range(200):  # the boat does not turn: TWA stays 0.7
        ap.command(0.05, np.array([0.0]), np.array([0.0]), np.array([0.7]), np.array([3.0]))
        assert 0.7 - ap.ref[0] <= REF_LEAD_MAX_RAD + 1e-12
    assert 0.7 - ap.ref[0] == pytest.approx(REF_LEAD_MAX_RAD)
    g = AutopilotGains(turn_accel_deg_s2=6.0, yaw_accel_per_v2=0.012)
    a = turn_accel_rad_s2(np.array([-3.0, 0.0, 1.0, 2.0, 4.0]), g)
    assert a[4] == pytest.approx(6.0 * DEG) and a[0] == pytest.approx(6.0 * DEG)  # astern too
    assert a[3] == pytest.approx(0.012 * 4.0)
    assert a[1] == pytest.approx(TURN_ACCEL_MIN_DEG_S2 * DEG)
    assert turn_accel_rad_s2(1.0, AutopilotGains()) == pytest.approx(6.0 * DEG)  # no schedule


def test_pacer_counts_overruns_against_absolute_deadlines():
    now = [0.0]
    slept = []

    def clock():
        return now[0]

    def sleep(s):
        slept.append(s)
        now[0] += s

    p = Pacer(0.02, factor=2.0, clock=clock, sleep=sleep)  # deadlines every 10 ms
    now[0] += 0.004
    p.wait(1)  # on time: sleeps 6 ms
    now[0] += 0.025
    p.wait(2)  # finished at 35 ms, deadline 20 ms: overrun, no sleep
    now[0] += 0.001
    p.wait(3)  # 36 ms vs deadline 30 ms: still late (schedule not shifted)
    now[0] += 0.001
    p.wait(4)  # 37 ms vs 40 ms: back on time
    assert p.overruns == 2
    assert slept[0] == pytest.approx(0.006)
    assert slept[-1] == pytest.approx(0.003)
    rep = p.report()
    assert rep["overruns"] == 2 and rep["realtime_target"] == 2.0


def test_single_boat_autopilot_path_equals_batched_path():
    rng = np.random.default_rng(4)
    g = AutopilotGains(turn_rate_deg_s=8.0, turn_accel_deg_s2=4.0, ki=0.1)
    one = Autopilot(1, g, "twa")
    two = Autopilot(2, g, "twa")  # member 0 mirrors `one`, member 1 is different
    for ap in (one, two):
        ap.reset(np.full(ap.n, 0.7), np.zeros(ap.n), np.full(ap.n, 0.05), np.full(ap.n, 3.0))
        ap.set_target(np.ones(ap.n, bool), np.full(ap.n, -0.7))
        ap.start_turn(np.ones(ap.n, bool), np.full(ap.n, 0.7))
    for _ in range(300):  # speeds through rest and astern too
        psi, r, twd, u = rng.uniform(-1, 1), rng.uniform(-0.2, 0.2), 0.7, rng.uniform(-1, 4)
        a = one.command(0.05, np.array([psi]), np.array([r]), np.array([twd]), np.array([u]))
        b = two.command(0.05, np.array([psi, 0.3]), np.array([r, 0.0]), np.array([twd, twd]),
                        np.array([u, 2.0]))
        assert a[0] == pytest.approx(b[0], abs=1e-12)
        assert one.bias[0] == pytest.approx(two.bias[0], abs=1e-12)
        assert one.ref[0] == pytest.approx(two.ref[0], abs=1e-12)


def test_single_boat_apparent_wind_path_equals_batched_path():
    from yachtsim.forces.wind import apparent_wind_body, awa_aws_from_relative
    from yachtsim.sim.simulation import fast_apparent_wind

    rng = np.random.default_rng(0)
    eta = rng.standard_normal((3, 6)) * 0.3
    nu = rng.standard_normal((3, 6))
    ce = np.array([1.0, 0.0, -8.0])
    tws, twd = np.full(3, 6.0), np.full(3, 0.4)
    va, _ = apparent_wind_body(tws, twd, eta[:, 3:6], nu, ce, -eta[:, 2])
    aws, awa = awa_aws_from_relative(va)
    a2, w2 = fast_apparent_wind(tws, twd, eta, nu, ce)
    assert np.allclose(a2, aws) and np.allclose(w2, awa)
    a1, w1 = fast_apparent_wind(tws[:1], twd[:1], eta[:1], nu[:1], ce)
    assert a1[0] == pytest.approx(aws[0], abs=1e-12) and w1[0] == pytest.approx(awa[0], abs=1e-12)


def test_autopilot_hands_the_steady_helm_over_to_the_new_tack():
    """The integral (the steady helm, 4 deg on starboard tack) is mirrored when the TWA changes
    sign in a tack; before, the old tack's correction stayed and every tack overshot."""
    g = AutopilotGains(u_ref_ms=4.0)
    ap = Autopilot(1, g, "twa")
    ap.reset(np.array([0.7]), np.array([-0.7]), np.array([4 * DEG]), np.array([4.0]))
    assert ap.bias[0] == pytest.approx(4 * DEG)  # bumpless start (at the reference speed)
    slow = Autopilot(1, g, "twa")  # slower than the reference: the same rudder is less helm
    slow.reset(np.array([0.7]), np.array([-0.7]), np.array([4 * DEG]), np.array([2.0]))
    assert slow.bias[0] * slow.gain_factor(np.array([2.0]))[0] == pytest.approx(4 * DEG)
    ap.set_target(np.array([True]), np.array([-0.7]))
    ap.start_turn(np.array([True]), np.array([0.7]))
    twd = np.array([0.0])
    ap.command(0.02, np.array([-0.1]), np.zeros(1), twd, np.array([4.0]))  # TWA +0.1: not yet
    assert ap.bias[0] > 0.0
    ap.command(0.02, np.array([0.1]), np.zeros(1), twd, np.array([4.0]))  # through head to wind
    assert ap.bias[0] < 0.0 and abs(ap.bias[0] + 4 * DEG) < 0.2 * DEG
    assert ap.handover[0] == 0.0


def test_autopilot_reverses_the_rudder_astern_and_centres_it_at_rest():
    g = AutopilotGains(ki=0.0)
    cmds = {}
    for v in (3.0, 0.0, -1.0):
        ap = Autopilot(1, g, "heading")
        ap.reset(np.zeros(1), np.zeros(1))
        ap.set_target(np.array([True]), np.array([0.2]))
        ap.ref = np.array([0.2])  # a heading error of +0.2 rad: turn to starboard
        cmds[v] = float(ap.command(0.02, np.zeros(1), np.zeros(1), np.zeros(1),
                                   np.array([v]))[0])
    assert cmds[3.0] > 0.0  # ahead: rudder to starboard turns the bow to starboard
    assert cmds[-1.0] < 0.0  # astern the rudder's effect reverses
    assert cmds[0.0] == 0.0  # at rest it has none
