"""Every gate of `yachtsim run` is measured (value and limit) and fails on a run built to fail
it; the runs below are real simulations (YD-41, 12 kn unless said otherwise):

* GOOD: a tack with the default autopilot;
* FALLBACK: a failed tack: the boat luffs through head to wind to TWA -10 and falls back onto
  the old tack (the old head_to_wind gate passed it: the TWA changed sign);
* SLUGGISH: a tack with a badly tuned autopilot (kp 4, ki 0.5, little damping) that
  overshoots the new tack by 10 deg and swings about it (low and fast: the old
  speed_recovered gate passed that);
* IRONS: released at rest head to wind with the sheets eased, rudder centred: it goes astern;
* ZIGZAG: one zig-zag cycle 40/50 deg TWA with 5 deg of rudder.
"""

from __future__ import annotations

import copy
from functools import cache
from pathlib import Path

import numpy as np
import pytest
from yachtsim.sim.api import execute, setup_scenario
from yachtsim.sim.gates import gate_results, gate_values_json
from yachtsim.sim.scenario import scenario_from_dict

ROOT = Path(__file__).resolve().parent.parent
pytestmark = pytest.mark.slow


def _scn(data: dict):
    base = {"boat": "boats/yd41.toml", "dt_s": 0.05, "wind": {"tws_kn": 12.0},
            "initial": {"mode": "steady", "twa_deg": "beat", "sail_set": "main+jib"}}
    base.update(data)
    return scenario_from_dict(base, ROOT / "scenarios" / "gates.toml")


@cache
def run(name: str):
    if name == "GOOD":
        s = _scn({"duration_s": 45.0, "manoeuvres": [{"type": "tack", "t_s": 5.0}]})
    elif name == "FALLBACK":
        s = _scn({"duration_s": 30.0, "manoeuvres": [
            {"type": "heading", "t_s": 2.0, "heading_deg": 10.0},
            {"type": "heading", "t_s": 8.0, "heading_deg": 320.0}]})
    elif name == "SLUGGISH":
        s = _scn({"duration_s": 45.0, "autopilot": {"kp": 4.0, "ki": 0.5, "kd": 0.2},
                  "manoeuvres": [{"type": "tack", "t_s": 5.0}]})
    elif name == "IRONS":
        s = _scn({"duration_s": 20.0, "controller": "none",
                  "initial": {"mode": "explicit", "speed_kn": 0.0, "heading_deg": 0.0,
                              "twa_deg": 0.0, "sheet": 0.0, "sail_set": "main+jib"}})
    elif name == "ZIGZAG":
        s = _scn({"duration_s": 70.0, "initial": {"mode": "steady", "twa_deg": 45.0,
                                                  "sail_set": "main+jib"},
                  "manoeuvres": [{"type": "zigzag", "t_s": 2.0, "rudder_deg": 5.0,
                                  "twa_low_deg": 40.0, "twa_high_deg": 50.0, "cycles": 1}]})
    else:
        raise KeyError(name)
    return execute(setup_scenario(s))


def gates(name: str, **limits) -> dict:
    """The gates of run ``name`` re-evaluated with the limits given (the run is not redone)."""
    r = run(name)
    setup = copy.copy(r.setup)
    scn = copy.copy(setup.scenario)
    scn.data = dict(scn.data, gates=limits)
    setup.scenario = scn
    return gate_values_json(gate_results(setup, r.records))


def passed(name: str, key: str, **limits) -> bool:
    res = gates(name, **limits)
    k = "speed_recovered" if key == "speed_recovered_pct" else key
    return res[k]["passed"]


def test_tack_within_s_needs_the_boat_settled_on_the_new_tack():
    assert passed("GOOD", "tack_within_s", tack_within_s=20.0)
    assert not passed("FALLBACK", "tack_within_s", tack_within_s=25.0)  # never on the new tack
    v = gates("SLUGGISH", tack_within_s=20.0)["tack_within_s"]
    assert not v["passed"]  # it passes through the band while overshooting: does not count
    good = gates("GOOD", tack_within_s=20.0)["tack_within_s"]["value"]
    assert 5.0 < good < 20.0


def test_head_to_wind_needs_the_other_tack():
    assert passed("GOOD", "head_to_wind", head_to_wind=True)
    # through head to wind (the TWA changes sign) and back onto the old tack: a failed tack
    tw = run("FALLBACK").records["twa_deg"][:, 0]
    assert tw.min() < -5.0 and tw[-1] > 30.0
    assert not passed("FALLBACK", "head_to_wind", head_to_wind=True)


def test_speed_recovered_counts_only_on_the_target_twa():
    v = gates("GOOD", speed_recovered_pct=95.0, speed_recovered_within_s=35.0)
    assert v["speed_recovered"]["passed"] and v["speed_recovered"]["limit"] == [95.0, 35.0]
    assert not passed("GOOD", "speed_recovered_pct", speed_recovered_pct=95.0,
                      speed_recovered_within_s=4.0)  # not back within 4 s of the tack
    # the sluggish autopilot sails low (TWA beyond the target) and fast: not a recovery
    r = run("SLUGGISH")
    twa = r.records["twa_deg"][:, 0]
    assert np.max(-twa) > np.degrees(r.setup.twa0_rad[0]) + 3.0  # low on the new tack
    assert not passed("SLUGGISH", "speed_recovered_pct", speed_recovered_pct=95.0,
                      speed_recovered_within_s=12.0)


def test_overshoot_and_settle():
    g = gates("GOOD", overshoot_max_deg=3.0, settle_within_s=10.0)
    assert g["overshoot_max_deg"]["passed"] and g["settle_within_s"]["passed"]
    s = gates("SLUGGISH", overshoot_max_deg=3.0, settle_within_s=10.0)
    assert s["overshoot_max_deg"]["value"] > 3.0 and not s["overshoot_max_deg"]["passed"]
    assert not s["settle_within_s"]["passed"]
    # no tack in the run: nothing to measure, the gate fails (value null in JSON)
    f = gates("FALLBACK", overshoot_max_deg=3.0)["overshoot_max_deg"]
    assert not f["passed"] and f["value"] == float("inf")


def test_turn_bounds():
    r = run("GOOD")
    hd = np.unwrap(np.radians(r.records["heading_deg"][:, 0]))
    turn = abs(np.degrees(hd[-1] - hd[0]))
    g = gates("GOOD", turn_min_deg=60.0, turn_max_deg=60.0)
    assert g["turn_min_deg"]["value"] == pytest.approx(turn)
    assert g["turn_min_deg"]["passed"] and not g["turn_max_deg"]["passed"]  # a tack > 60 deg
    assert not passed("FALLBACK", "turn_min_deg", turn_min_deg=20.0)  # back where it started


def test_heel_speed_and_hold_bounds():
    rec = run("GOOD").records
    g = gates("GOOD", peak_heel_max_deg=20.0, speed_hold_pct=2.0, heel_hold_deg=2.0,
              min_speed_below_kn=3.0, final_speed_below_kn=3.0, final_twa_max_deg=20.0)
    assert g["peak_heel_max_deg"]["value"] == pytest.approx(np.abs(rec["heel_deg"]).max())
    for k in g:  # a tack heels over 20 deg, changes speed and heel, never stops
        assert not g[k]["passed"], k
    assert g["min_speed_below_kn"]["value"] == pytest.approx(rec["speed_kn"].min())


def test_sternway_and_mean_speed_in_irons():
    rec = run("IRONS").records
    spd = rec["speed_kn"][:, 0]
    sog = rec["sog_kn"][:, 0]
    assert spd.min() < -0.3  # blown astern: signed speed through the water is negative
    assert np.all(sog >= 0.0)
    g = gates("IRONS", sternway_max_kn=0.2, mean_speed_min_kn=1.0)
    assert g["sternway_max_kn"]["value"] == pytest.approx(-spd.min())
    assert not g["sternway_max_kn"]["passed"] and not g["mean_speed_min_kn"]["passed"]
    assert gates("GOOD", sternway_max_kn=0.2)["sternway_max_kn"]["passed"]


def test_distance_lost_bound():
    good = gates("GOOD", distance_lost_max_m=1e6)["distance_lost_max_m"]["value"]
    bad = gates("SLUGGISH", distance_lost_max_m=1e6)["distance_lost_max_m"]["value"]
    assert bad > good  # the overshooting tack loses more
    lim = 0.5 * (good + bad)
    assert passed("GOOD", "distance_lost_max_m", distance_lost_max_m=lim)
    assert not passed("SLUGGISH", "distance_lost_max_m", distance_lost_max_m=lim)


def test_twa_range_and_zigzag_overshoot():
    z = gates("ZIGZAG", twa_range_deg=[35.0, 55.0], zigzag_overshoot_max_deg=10.0)
    lo, hi = z["twa_range_deg"]["value"]
    assert lo < 40.0 and hi > 50.0  # it swings past both switching angles
    assert z["twa_range_deg"]["passed"] and z["zigzag_overshoot_max_deg"]["passed"]
    ov = z["zigzag_overshoot_max_deg"]["value"]
    assert ov == pytest.approx(max(40.0 - lo, hi - 50.0))
    assert not passed("ZIGZAG", "zigzag_overshoot_max_deg", zigzag_overshoot_max_deg=0.5 * ov)
    # a tack is no zig-zag: abs(TWA) leaves [35, 55] and there are no cycles
    t = gates("GOOD", twa_range_deg=[35.0, 55.0], zigzag_overshoot_max_deg=10.0)
    assert not t["twa_range_deg"]["passed"] and not t["zigzag_overshoot_max_deg"]["passed"]
