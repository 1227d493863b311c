"""Branching a simulation from an instant of a recorded log.

Two layers: the branch machinery (helm, wind, initial state, comparison, CLI output) with a
tiny kinematic stand-in for `sim.api` (first-order yaw response to the rudder), so it is
tested whatever the state of the simulator; and the same with the real simulator.
"""

from __future__ import annotations

import json
import math
import sys
import types
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest
from yachtsim.sim.estimation import estimate_state
from yachtsim.sim.estimation.synthetic import kinematic_track
from yachtsim.sim.replay import branch

KN = 1852 / 3600


@dataclass
class _Controls:
    rudder_rad: float | None = None


class _State:
    def __init__(self, **kw):
        self.__dict__.update(kw)

    @classmethod
    def from_nav(cls, **kw):
        return cls(**kw)


class _Sim:
    """u and drift angle constant; r' = (K u delta - r) / tau; TWA from the wind field."""

    def __init__(self, init, wind, dt_s):
        self.s = init
        self.wind = wind
        self.dt = dt_s
        self.t_s = 0.0
        self.psi = init.heading_rad
        self.r = init.yaw_rate_rad_s
        self.n, self.e = init.north_m, init.east_m
        self.u = init.speed_ms
        self.beta = init.drift_rad

    @classmethod
    def from_parts(cls, boat, init, wind, controller="none", autotrim=True, dt_s=0.05, **kw):
        return cls(init, wind, dt_s)

    def step(self, c=None):
        d = 0.0 if c is None or c.rudder_rad is None else c.rudder_rad
        self.r += self.dt * (0.3 * self.u * d - self.r) / 1.0
        self.psi += self.r * self.dt
        v = self.u / math.cos(self.beta)
        self.n += v * math.cos(self.psi + self.beta) * self.dt
        self.e += v * math.sin(self.psi + self.beta) * self.dt
        self.t_s += self.dt

    def observe(self):
        _, twd = self.wind.at(self.t_s)
        twa = math.atan2(math.sin(twd - self.psi), math.cos(twd - self.psi))
        return {"heading_deg": np.array([math.degrees(self.psi) % 360]),
                "yaw_rate_deg_s": np.array([math.degrees(self.r)]),
                "twa_deg": np.array([math.degrees(twa)]), "north_m": np.array([self.n]),
                "east_m": np.array([self.e]), "speed_kn": np.array([self.u / KN]),
                "heel_deg": np.array([0.0])}


@pytest.fixture()
def standin(monkeypatch):
    mod = types.ModuleType("yachtsim.sim.api")
    mod.Simulation, mod.Controls, mod.BoatState = _Sim, _Controls, _State
    monkeypatch.setitem(sys.modules, "yachtsim.sim.api", mod)


@pytest.fixture(scope="module")
def synth():
    track, truth = kinematic_track(seed=4, current_n_kn=0.0, current_e_kn=0.0)
    return track, truth, estimate_state(track)


class _Boat:
    class hull:  # noqa: N801
        loa_m = 12.5


def test_keep_heading_branch_follows_the_record(standin, synth):
    track, truth, est = synth
    # a straight leg: the branch stays on the recorded track
    res = branch(track, est, _Boat, 20.0, "keep-heading", duration_s=100.0)
    c = res.comparison
    assert max(r["separation_m"] for r in c["series"]) < 8.0
    assert abs(c["distance_gained_m"]) < 8.0  # 330 m sailed; speed estimate +-0.1 kn
    assert c["boat_length_m"] == 12.5
    assert res.track["t_s"][0] == 20.0 and res.track["t_s"][-1] == pytest.approx(120.0)
    # through the tack at 150 s the helm follows the recorded heading (the stand-in keeps
    # its speed, the recording slows in the tack, so only the heading is compared)
    res = branch(track, est, _Boat, 140.0, "keep-heading", duration_s=30.0)
    t = res.track["t_s"]
    rec = np.interp(t, truth.t_s, np.unwrap(truth.hdg_rad))
    err = np.degrees(np.angle(np.exp(1j * (np.radians(res.track["heading_deg"]) - rec))))
    assert np.max(np.abs(err)) < 10.0
    assert np.max(np.abs(err[t > 160])) < 5.0 and abs(err[-1]) < 2.0


def test_not_tacking_loses_ground_against_the_recorded_tack(standin, synth):
    """Recorded: tack at 150 s. Branch at 140 s holding TWA: keeps going on starboard.
    Both sail at the same speed at 42 deg, so the VMG is equal: no ground gained upwind,
    but the separation grows (the paper's "where would we be")."""
    track, truth, est = synth
    res = branch(track, est, _Boat, 140.0, "twa:42", duration_s=40.0)
    c = res.comparison
    assert c["separation_m"] > 50.0
    # the recorded boat loses 35 % speed in its tack: holding on gains ground upwind
    assert c["distance_gained_m"] > 3.0
    assert c["distance_gained_boat_lengths"] == pytest.approx(c["distance_gained_m"] / 12.5)


def test_tack_now_turns_through_the_wind(standin, synth):
    track, truth, est = synth
    res = branch(track, est, _Boat, 60.0, "tack", duration_s=40.0)
    twa = res.track["twa_deg"]
    assert twa[0] > 30 and twa[-1] < -30  # starboard -> port
    assert np.nanmin(np.abs(twa)) < 5.0  # through head to wind, not round by a gybe


def test_cli_branch_json_has_distance_gained(standin, tmp_path, capsys):
    from yachtsim.cli.main import main

    track, _ = kinematic_track(seed=4, duration_s=200.0)
    # write the synthetic log as our MCAP and replay it through the CLI
    from yachtsim.logs.mcap_writer import write_run
    from yachtsim.sim.estimation import estimate_state as es
    from yachtsim.sim.replay import recorded_run_track

    e = es(track)
    d = recorded_run_track(track, e)
    d["rudder_deg"] = np.zeros(len(track))
    p = tmp_path / "synth.mcap"
    write_run(p, {"boat": d}, origin_lat_deg=e.origin_lat_deg, origin_lon_deg=e.origin_lon_deg)
    out = tmp_path / "b.mcap"
    rc = main(["replay", str(p), "--branch-at", "100", "--whatif", "keep-heading",
               "--duration", "20", "--course", "0", "-o", str(out), "--json"])
    assert rc == 0
    r = json.loads(capsys.readouterr().out)
    assert isinstance(r["distance_gained_m"], float) and abs(r["distance_gained_m"]) < 10
    assert r["branch"]["whatif"] == "keep-heading" and "course_gained_m" in r["branch"]
    from yachtsim.logs.mcap_reader import read_run

    assert set(read_run(out).tracks) == {"recorded", "simulated"}


@pytest.fixture(scope="module")
def simlog():
    pytest.importorskip("yachtsim.sim.api")
    from yachtsim.forces.boat import load_boat
    from yachtsim.sim.estimation.synthetic import simulated_track

    boat = load_boat(Path(__file__).parents[1] / "scenarios" / "boats" / "yd41.toml")
    track, truth = simulated_track(boat, duration_s=70.0, tack_times_s=(35.0,), seed=3)
    return boat, track, truth, estimate_state(track)


def test_real_simulator_keep_heading_stays_near_the_record(simlog):
    """A log made by the simulator itself, branched with keep-heading: the same boat in the
    same wind must stay on the recorded track for the first seconds and through the tack."""
    boat, track, truth, est = simlog
    res = branch(track, est, boat, 10.0, "keep-heading", duration_s=20.0, dt_s=0.1)
    sep = {round(r["t_s"]): r["separation_m"] for r in res.comparison["series"]}
    assert sep[15] < 2.0  # first 5 s: within GPS noise
    assert sep[30] < 6.0
    assert abs(res.comparison["distance_gained_m"]) < 4.0
    # through the tack
    res = branch(track, est, boat, 30.0, "keep-heading", duration_s=30.0, dt_s=0.1)
    twa = res.track["twa_deg"]
    assert twa[0] > 30 and twa[-1] < -30
    assert res.comparison["separation_m"] < 15.0


def test_real_simulator_keep_rudder_and_tack(simlog):
    boat, track, truth, est = simlog
    res = branch(track, est, boat, 10.0, "keep-rudder", duration_s=10.0, dt_s=0.1)
    assert res.comparison["separation_m"] < 5.0
    # tacking at 10 s instead of 35 s: on port tack while the record is on starboard
    res = branch(track, est, boat, 10.0, "tack", duration_s=20.0, dt_s=0.1)
    assert res.track["twa_deg"][-1] < -30
    assert res.comparison["separation_m"] > 20.0


def test_real_simulator_scenario_whatif(simlog, tmp_path):
    boat, track, truth, est = simlog
    scn = tmp_path / "bear.toml"
    boats = Path(__file__).parents[1] / "scenarios" / "boats" / "yd41.toml"
    scn.write_text(
        f'name = "bear"\nboat = "{boats}"\nduration_s = 20.0\n[wind]\ntws_kn = 5.0\n'
        '[initial]\nmode = "explicit"\nspeed_kn = 6.0\ntwa_deg = 40.0\n'
        '[[manoeuvres]]\ntype = "bear_away"\nt_s = 2.0\ntwa_deg = 90.0\n'
    )
    res = branch(track, est, boat, 10.0, str(scn), duration_s=20.0, dt_s=0.1)
    assert res.track["twa_deg"][-1] > 70.0  # the scenario's manoeuvre, from the estimate
    # the recorded wind (12 kn), not the scenario's 5 kn
    assert res.track["tws_kn"][0] == pytest.approx(12.0, abs=0.5)
    assert any("scenario" in n for n in res.notes)


def test_cli_branch_with_start_line_and_opponent(standin, tmp_path, capsys):
    """Start line across the course 150 m north of the start; gun at 60 s."""
    import pymap3d
    from yachtsim.logs.mcap_writer import write_run
    from yachtsim.sim.replay import recorded_run_track

    from yachtsim.cli.main import main

    track, _ = kinematic_track(seed=6, duration_s=120.0, tack_times_s=(), current_n_kn=0.0,
                               current_e_kn=0.0)
    e = estimate_state(track)
    p = tmp_path / "own.mcap"
    write_run(p, {"boat": recorded_run_track(track, e)}, origin_lat_deg=e.origin_lat_deg,
              origin_lon_deg=e.origin_lon_deg)
    la, lo, _ = pymap3d.ned2geodetic(np.array([150.0, 150.0]), np.array([-300.0, 300.0]),
                                     np.zeros(2), e.origin_lat_deg, e.origin_lon_deg, 0.0)
    line = f"{la[0]},{lo[0]},{la[1]},{lo[1]}"
    rc = main(["replay", str(p), "--branch-at", "30", "--whatif", "twa:60", "--duration", "40",
               "--start-line", line, "--gun", "60", "--opponent", str(p),
               "--opponent-whatif", "keep-heading", "--json"])
    assert rc == 0
    r = json.loads(capsys.readouterr().out)
    s = r["branch"]["start"]
    # recorded: 60 s at ~3.2 m/s VMG-ish north... compute from the record itself
    n60 = float(np.interp(60.0, e.t_s, e.north_m))
    assert s["recorded_to_line_m"] == pytest.approx(150.0 - n60, abs=0.5)
    # bearing away to TWA 60 makes less ground to windward: further behind the line
    assert s["simulated_to_line_m"] > s["recorded_to_line_m"]
    assert r["distance_gained_m"] < 0
    assert abs(r["opponent_branch"]["distance_gained_m"]) < 5.0
    rc = main(["replay", str(p), "--branch-at", "30", "--whatif", "tack", "--duration", "10"])
    assert rc == 0
    text = capsys.readouterr().out
    assert "branch at 30.0 s, tack, boat YD-41 (default):" in text and "boat lengths" in text
    assert "against the keep-heading baseline" in text
    assert "warning: the branch sails the default boat YD-41" in text
